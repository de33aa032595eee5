"""Simulated Kinect v2 scan: deterministic, no underside, table removed, thin parts thin out."""
import numpy as np
import pytest

from ptool.errors import PtoolError
from ptool.io import Cloud
from ptool.data.kinect import depth_sigma, intrinsics, lay_on_table, simulate_kinect_scan, table_plane

RADIUS_M = 0.05


@pytest.fixture(scope="module")
def sphere():
    import open3d as o3d

    return o3d.geometry.TriangleMesh.create_sphere(RADIUS_M, 40)


@pytest.fixture(scope="module")
def sphere_scan(sphere):
    return simulate_kinect_scan(sphere, seed=0)


def test_deterministic_for_a_seed(sphere, sphere_scan):
    again = simulate_kinect_scan(sphere, seed=0)
    np.testing.assert_array_equal(sphere_scan.points, again.points)
    other = simulate_kinect_scan(sphere, seed=1)
    assert len(other) != len(sphere_scan) or not np.array_equal(other.points, sphere_scan.points)


def test_underside_is_hidden_and_table_removed(sphere_scan):
    z = sphere_scan.points[:, 2]
    assert len(sphere_scan) > 1000
    # Cameras at most 50 degrees off vertical see no lower than ~40 degrees below the
    # equator (z = 0.36 r); nothing of the underside or of the table is left.
    assert z.min() > 0.25 * RADIUS_M
    assert z.max() == pytest.approx(2 * RADIUS_M, abs=0.01)
    xy = np.linalg.norm(sphere_scan.points[:, :2], axis=1)
    assert xy.max() < RADIUS_M + 0.01                 # no table fragments around the ball
    # the scan is the sphere's surface, up to the depth noise
    r = np.linalg.norm(sphere_scan.points - [0, 0, RADIUS_M], axis=1)
    assert np.median(np.abs(r - RADIUS_M)) < 0.003
    assert sphere_scan.normals is not None
    up = np.einsum("ij,ij->i", sphere_scan.normals, (sphere_scan.points - [0, 0, RADIUS_M]) / r[:, None])
    assert np.mean(up > 0.5) > 0.9                    # oriented outwards (towards the cameras)


def test_thin_part_loses_points():
    """A 3 mm rod next to a 30 mm bar: the rod keeps far fewer points per unit of area."""
    import open3d as o3d

    bar = o3d.geometry.TriangleMesh.create_box(0.2, 0.03, 0.02)
    rod = o3d.geometry.TriangleMesh.create_box(0.2, 0.003, 0.02)
    rod.translate((0, 0.1, 0))
    scan = simulate_kinect_scan(bar + rod, seed=0)
    # in the table frame the bar and rod sit side by side across y: split at the gap
    y = scan.points[:, 1]
    sides = [y < y.min() + 0.05, y > y.max() - 0.05]
    counts = sorted(int(s.sum()) for s in sides)
    assert counts[0] < 0.3 * counts[1]


def test_noise_model_and_camera():
    np.testing.assert_allclose(depth_sigma(0.0), 1.5e-3)
    np.testing.assert_allclose(depth_sigma(0.8), 1.5e-3 + 2.5e-3 * 0.64)
    K = intrinsics()
    assert K[0, 2] == 256 and K[1, 2] == 212 and 355 < K[0, 0] < 370 and 355 < K[1, 1] < 375


def test_lay_on_table_puts_thin_axis_up():
    rng = np.random.default_rng(0)
    pts = rng.random((500, 3)) * [0.01, 0.3, 0.05] + 2.0
    rot, shift = lay_on_table(pts)
    world = pts @ rot.T + shift
    ext = np.ptp(world, axis=0)
    assert ext[0] > ext[1] > ext[2] and abs(world[:, 2].min()) < 1e-9


def test_needs_a_mesh():
    with pytest.raises(PtoolError, match="needs a mesh"):
        simulate_kinect_scan(Cloud(np.zeros((10, 3))))


def test_table_plane_finds_the_plane_and_repeats_for_a_seed():
    rng = np.random.default_rng(5)
    table = np.c_[rng.uniform(-0.2, 0.2, (800, 2)), rng.normal(0.0, 0.001, 800)]
    tool = rng.uniform([-0.05, -0.02, 0.01], [0.05, 0.02, 0.04], (300, 3))
    pts = np.vstack([table, tool])
    plane = table_plane(pts, 0.006, np.random.default_rng(0))
    assert abs(abs(plane[2]) - 1.0) < 1e-3 and abs(plane[3]) < 1e-3
    np.testing.assert_array_equal(plane, table_plane(pts, 0.006, np.random.default_rng(0)))
    with pytest.raises(PtoolError, match="collinear"):
        table_plane(np.c_[np.linspace(0, 1, 50), np.zeros((50, 2))], 0.006, np.random.default_rng(0))
