"""Automatic segmentation: a synthetic two-part tool comes apart at its concave neck."""
import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

from ptool.errors import PtoolError
from ptool.geometry.segmentation import (estimate_normals, segment_cloud, supervoxels,
                                voxel_downsample)

HANDLE_TOP_M = 0.25


def hammer_cloud(n=3000, seed=0):
    """A cylinder handle (r 12 mm, 250 mm) with a box head on top; points, normals, part id."""
    import open3d as o3d

    handle = o3d.geometry.TriangleMesh.create_cylinder(0.012, HANDLE_TOP_M, 24, 4)
    handle.translate((0, 0, HANDLE_TOP_M / 2))
    head = o3d.geometry.TriangleMesh.create_box(0.03, 0.11, 0.035)
    head.translate((-0.015, -0.055, HANDLE_TOP_M))
    mesh = handle + head
    mesh.compute_vertex_normals()
    o3d.utility.random.seed(seed)
    pcd = mesh.sample_points_poisson_disk(n)
    points = np.asarray(pcd.points)
    # the head's bottom face (z = 0.25) belongs to the head
    return points, np.asarray(pcd.normals), (points[:, 2] > HANDLE_TOP_M - 5e-4).astype(int)


@pytest.fixture(scope="module")
def hammer():
    return hammer_cloud()


def test_two_part_tool_is_recovered(hammer):
    points, normals, truth = hammer
    # With the ToolWeb-tuned 3 % minimum segment a sliver at the neck can stay its own part;
    # 5 % folds it back (the default still scores ARI > 0.8: next test).
    segs = segment_cloud(points, normals, seed=0, min_segment_frac=0.05)
    best = segs[0]
    assert best.n_segments == 2
    assert adjusted_rand_score(truth, best.labels) > 0.8
    assert best.labels.shape == (len(points),)
    assert np.isfinite(best.error) and best.error <= best.threshold
    assert len(best.segment_errors) == 2
    # best first: errors plus the part penalty never decrease down the list
    errors = [s.error for s in segs]
    assert errors[0] <= min(errors) + 0.0002 * (max(s.n_segments for s in segs) - 1) + 1e-12


def test_defaults_and_estimated_normals_also_work(hammer):
    points, normals, truth = hammer
    assert adjusted_rand_score(truth, segment_cloud(points, normals, seed=0)[0].labels) > 0.8
    best = segment_cloud(points, None, seed=0)[0]
    assert adjusted_rand_score(truth, best.labels) > 0.8


def test_deterministic_for_a_seed(hammer):
    points, normals, _ = hammer
    a = segment_cloud(points, normals, seed=3)
    b = segment_cloud(points, normals, seed=3)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.labels, y.labels)
        assert x.error == y.error


def test_fitting_in_two_processes_gives_the_same_segmentations(hammer):
    from concurrent.futures import ProcessPoolExecutor

    points, normals, _ = hammer
    here = segment_cloud(points, normals, seed=0)
    with ProcessPoolExecutor(2) as pool:
        there = segment_cloud(points, normals, seed=0, executor=pool)
    assert len(here) == len(there)
    for x, y in zip(here, there):
        np.testing.assert_array_equal(x.labels, y.labels)
        assert x.error == y.error and x.params == y.params


def test_single_convex_part_stays_whole():
    import open3d as o3d

    mesh = o3d.geometry.TriangleMesh.create_box(0.2, 0.04, 0.03)
    mesh.compute_vertex_normals()
    o3d.utility.random.seed(0)
    pcd = mesh.sample_points_poisson_disk(2000)
    best = segment_cloud(np.asarray(pcd.points), np.asarray(pcd.normals))[0]
    assert best.n_segments == 1


def test_estimate_normals_point_outwards():
    rng = np.random.default_rng(0)
    points = rng.standard_normal((800, 3))
    points = 0.05 * points / np.linalg.norm(points, axis=1, keepdims=True)
    normals = estimate_normals(points)
    radial = points / np.linalg.norm(points, axis=1, keepdims=True)
    assert np.mean(np.einsum("ij,ij->i", normals, radial) > 0.9) > 0.95


def test_voxel_downsample_and_supervoxels(hammer):
    points, normals, _ = hammer
    keep = voxel_downsample(points, 1000)
    assert 500 < len(keep) <= 1000 and len(np.unique(keep)) == len(keep)
    sv = supervoxels(points[keep], normals[keep], 0.02)
    assert sv.min() == 0 and len(np.unique(sv)) == sv.max() + 1 > 10


def test_bad_input_raises_ptool_error():
    with pytest.raises(PtoolError, match="too few"):
        segment_cloud(np.zeros((3, 3)))
    with pytest.raises(PtoolError, match="shape"):
        segment_cloud(np.zeros((20, 2)))
    bad = np.random.default_rng(0).random((50, 3))
    bad[0, 0] = np.nan
    with pytest.raises(PtoolError, match="NaN"):
        segment_cloud(bad)
