"""Ingesting web meshes: units, size priors, re-sampling, segmentation, and clear errors."""
import numpy as np
import pytest

from ptool.errors import PtoolError
from ptool.cli import main
from ptool.data.ingest import (DEFAULT_CATEGORY_SIZE_M, choose_scale, ingest,
                          resolve_category)
from ptool.io import Cloud, load_cloud, save_ply


def hammer_mesh_mm():
    """A box-handled hammer in millimetres: 25 x 25 x 300 handle, 30 x 110 x 35 head on top."""
    import open3d as o3d

    handle = o3d.geometry.TriangleMesh.create_box(25, 25, 300)
    handle.translate((-12.5, -12.5, 0))
    head = o3d.geometry.TriangleMesh.create_box(30, 110, 35)
    head.translate((-15, -55, 300))
    return handle + head


@pytest.fixture(scope="module")
def hammer_obj(tmp_path_factory):
    import open3d as o3d

    path = tmp_path_factory.mktemp("mesh") / "hammer_mm.obj"
    o3d.io.write_triangle_mesh(str(path), hammer_mesh_mm())
    return path


def test_round_trip_mm_hammer(hammer_obj, tmp_path):
    out = tmp_path / "hammer.ply"
    result = ingest(hammer_obj, "hammer", out=out, n_points=3000, seed=0)
    assert result.unit == "mm" and result.unit_factor == 0.001 and result.size_scale == 1.0
    lo, hi = DEFAULT_CATEGORY_SIZE_M["hammer"]
    assert lo <= result.size_m <= hi
    np.testing.assert_allclose(result.size_m, 0.335, atol=0.005)
    assert result.n_segments == 2
    assert "mm" in result.summary()
    back = load_cloud(out)                       # ToolWeb layout: segm (1-based), faces, normals
    assert len(back) == len(result.cloud) == pytest.approx(3000, rel=0.05)
    assert back.faces is not None and len(back.faces) > len(back) and back.normals is not None
    assert set(np.unique(back.segments)) == {1, 2}
    head = back.points[:, 2] > 0.2995
    head_label = np.bincount(back.segments[head]).argmax()
    assert np.mean(back.segments[head] == head_label) > 0.9      # the head is one segment
    assert np.mean(back.segments[~head] != head_label) > 0.85    # ... and mostly only the head


def test_choose_scale():
    assert choose_scale(0.3, (0.2, 0.4)) == ("m", 1.0, 1.0)
    assert choose_scale(30.0, (0.2, 0.4)) == ("cm", 0.01, 1.0)
    assert choose_scale(300.0, (0.2, 0.4)) == ("mm", 0.001, 1.0)
    unit, factor, scale = choose_scale(0.5, (0.2, 0.4))           # too big: shrunk to 0.4 m
    assert unit == "m" and scale == pytest.approx(0.8)


def test_category_aliases_and_priors():
    assert resolve_category("Frying pan")[0] == "frying_pan"
    assert resolve_category("tableknife")[0] == "knife"
    assert resolve_category("widget", {"widget": [0.1, 0.2]}) == ("widget", (0.1, 0.2))
    with pytest.raises(PtoolError, match="unknown category 'spork'.*known: "):
        resolve_category("spork")
    with pytest.raises(PtoolError, match="min <= max"):
        resolve_category("widget", {"widget": [0.3, 0.2]})


def test_unknown_category(hammer_obj):
    with pytest.raises(PtoolError, match="unknown category"):
        ingest(hammer_obj, "lightsaber", out=False)


def test_zero_faces(tmp_path):
    path = tmp_path / "points.ply"
    save_ply(Cloud(np.random.default_rng(0).random((100, 3))), path)
    with pytest.raises(PtoolError, match="no faces"):
        ingest(path, "hammer", out=False)


def test_three_points(tmp_path):
    path = tmp_path / "tri.obj"
    path.write_text("v 0 0 0\nv 0.3 0 0\nv 0 0.1 0\nf 1 2 3\n")
    with pytest.raises(PtoolError, match="only 3 vertices"):
        ingest(path, "hammer", out=False)


def test_degenerate_faces(tmp_path):
    path = tmp_path / "line.obj"
    path.write_text("v 0 0 0\nv 0.1 0 0\nv 0.2 0 0\nv 0.3 0 0\nf 1 2 3\nf 2 3 4\n")
    with pytest.raises(PtoolError, match="area"):
        ingest(path, "hammer", out=False)


def non_manifold_mesh(tmp_path):
    """The hammer with a fin: one extra triangle on a handle edge (three faces on one edge)."""
    import open3d as o3d

    mesh = hammer_mesh_mm()
    tri = np.asarray(mesh.triangles)
    v = np.asarray(mesh.vertices)
    a, b = tri[0, 0], tri[0, 1]
    fin = np.vstack([v, (v[a] + v[b]) / 2 + [0, 0, 0] + np.array([40.0, 40.0, 0.0])])
    tris = np.vstack([tri, [a, b, len(v)]])
    fmesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(fin), o3d.utility.Vector3iVector(tris))
    assert not fmesh.is_edge_manifold()
    path = tmp_path / "fin.ply"
    o3d.io.write_triangle_mesh(str(path), fmesh)
    return path


def test_non_manifold_strict_raises(tmp_path):
    with pytest.raises(PtoolError, match="not manifold"):
        ingest(non_manifold_mesh(tmp_path), "hammer", out=False, non_manifold="error")


def test_non_manifold_repaired_with_warning(tmp_path):
    with pytest.warns(UserWarning, match="non-manifold"):
        result = ingest(non_manifold_mesh(tmp_path), "hammer", out=False, n_points=1000)
    assert any("non-manifold" in r for r in result.repairs)
    assert result.path is None and len(result.cloud) > 900


def test_missing_file_and_cli_error(tmp_path, capsys):
    with pytest.raises(PtoolError, match="not found"):
        ingest(tmp_path / "nope.obj", "hammer")
    assert main(["ingest", str(tmp_path / "nope.obj"), "--category", "hammer"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ptool: error: ") and "not found" in err and "Traceback" not in err
    assert err.count("\n") == 1
