"""ScW baseline: signatures separate convex from concave parts; the SVM prefers ideal shapes."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from ptool.assessment.scw import BINS, ScW, part_signature, tool_descriptors


def sphere(n=800, seed=0, radius=0.05):
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return radius * normals, normals


def test_sphere_signature_is_convex_and_normalised():
    points, normals = sphere()
    sig = part_signature(points, normals).reshape(BINS, BINS)
    assert_allclose(sig.sum(), 1.0)
    assert sig[BINS // 2:].sum() > 0.99  # angles >= 0: convex pairs


def test_inward_normals_read_as_concave():
    points, normals = sphere()
    sig = part_signature(points, -normals).reshape(BINS, BINS)
    assert sig[: BINS // 2].sum() > 0.99


def two_part_tool(head_radius, seed):
    handle, hn = sphere(400, seed, 0.01)
    handle[:, 2] *= 10
    head, nn = sphere(400, seed + 1, head_radius)
    head[:, 2] *= 0.1
    points = np.vstack([handle, head + [0, 0, 0.12]])
    normals = np.vstack([hn, nn])
    segments = np.repeat([0, 1], 400)
    return points, normals, segments


def descriptors(head_radius, seed):
    points, normals, segments = two_part_tool(head_radius, seed)
    return tool_descriptors(points, segments, normals, seed=seed)


def test_svm_scores_ideal_shapes_above_others():
    model = ScW(nu=0.1).fit([descriptors(0.05, s) for s in range(6)])
    close = model.score(descriptors(0.05, 50))
    blob, bn = sphere(800, 60)
    far = model.score(tool_descriptors(blob, np.repeat([0, 1], 400), -bn, seed=60))
    assert close > far


def test_scw_descriptors_need_segments_and_match_the_tool_descriptors():
    from ptool.errors import PtoolError
    from ptool.assessment.scw import scw_descriptors
    from ptool.io import Cloud

    points, normals, segments = two_part_tool(0.03, 0)
    cloud = Cloud(points, normals)
    assert_allclose(scw_descriptors(cloud, segments, seed=0),
                    tool_descriptors(points, segments, normals=normals, seed=0))
    with pytest.raises(PtoolError, match="segments"):
        scw_descriptors(cloud, None, name="scan")
