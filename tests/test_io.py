"""Loader round trips on small files the tests write, and clear errors on bad files."""
import subprocess
import sys

import numpy as np
import open3d as o3d
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from plyfile import PlyData, PlyElement

from ptool import Cloud, PtoolError, load_cloud
from ptool.io import _ascii_ply, _plyfile_ply, sample_surface, save_ply

RNG = np.random.default_rng(0)
POINTS = RNG.normal(size=(50, 3))
SEGMENTS = RNG.integers(0, 4, size=50)
FACES = np.array([[0, 1, 2], [2, 3, 4], [4, 5, 0]])


def write_ply(path, text: bool, points=POINTS, segments=SEGMENTS, faces=FACES):
    vertex = np.empty(len(points), dtype=[("x", "f4"), ("y", "f4"), ("z", "f4"), ("segm", "i4")])
    for k, c in enumerate("xyz"):
        vertex[c] = points[:, k]
    vertex["segm"] = segments
    face = np.empty(len(faces), dtype=[("vertex_indices", "i4", (3,))])
    face["vertex_indices"] = faces
    PlyData([PlyElement.describe(vertex, "vertex"), PlyElement.describe(face, "face")],
            text=text).write(str(path))


@pytest.mark.parametrize("text", [True, False])
def test_ply_round_trip_keeps_points_segments_faces(tmp_path, text):
    path = tmp_path / "tool.ply"
    write_ply(path, text)
    cloud = load_cloud(path)
    assert_allclose(cloud.points, POINTS, atol=1e-6)
    assert_array_equal(cloud.segments, SEGMENTS)
    assert_array_equal(cloud.faces, FACES)
    assert cloud.normals is None


def write_dataset_ply(path, quads=False):
    """An ASCII PLY laid out as the datasets' (segments, normals, colours, triangles)."""
    names = [("x", "f4"), ("y", "f4"), ("z", "f4"), ("segm", "i4"), ("nx", "f4"), ("ny", "f4"),
             ("nz", "f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1")]
    vertex = np.zeros(len(POINTS), dtype=names)
    for k, c in enumerate("xyz"):
        vertex[c] = POINTS[:, k] * 0.1234567
        vertex["n" + c] = POINTS[:, (k + 1) % 3]
    vertex["segm"], vertex["red"] = SEGMENTS, 255
    faces = [[0, 1, 2, 3]] if quads else FACES
    face = np.empty(len(faces), dtype=[("vertex_indices", "O")])
    face["vertex_indices"] = [np.asarray(f, dtype="i4") for f in faces]
    PlyData([PlyElement.describe(vertex, "vertex"), PlyElement.describe(face, "face")],
            text=True).write(str(path))


def test_ascii_ply_reads_what_plyfile_reads(tmp_path):
    path = tmp_path / "tool.ply"
    write_dataset_ply(path)
    (vertex, faces), (expected_vertex, expected_faces) = _ascii_ply(path), _plyfile_ply(path)
    assert vertex.dtype == expected_vertex.dtype
    assert vertex.tobytes() == expected_vertex.tobytes()
    assert faces.dtype == np.int64
    assert_array_equal(faces, expected_faces)


@pytest.mark.parametrize("edit", ["quads", "float segment", "short line", "long line",
                                  "blank line", "missing rows", "binary"])
def test_ascii_ply_leaves_other_files_to_plyfile(tmp_path, edit):
    path = tmp_path / "tool.ply"
    if edit == "binary":
        write_ply(path, text=False)
        assert _ascii_ply(path) is None
        return
    write_dataset_ply(path, quads=edit == "quads")
    head, body = path.read_text().split("end_header\n")
    lines = body.split("\n")
    if edit == "float segment":
        lines[0] = lines[0].replace(f" {SEGMENTS[0]} ", f" {SEGMENTS[0]}.5 ", 1)
    elif edit in ("short line", "long line"):
        lines[3] = lines[3].rsplit(" ", 1)[0] if edit == "short line" else lines[3] + " 7"
    elif edit == "blank line":
        lines.insert(5, "")
    elif edit == "missing rows":
        lines = lines[:10]
    path.write_text(head + "end_header\n" + "\n".join(lines))
    assert _ascii_ply(path) is None


def test_save_ply_round_trip_with_normals(tmp_path):
    normals = POINTS / np.linalg.norm(POINTS, axis=1, keepdims=True)
    save_ply(Cloud(POINTS, normals, FACES, SEGMENTS), tmp_path / "out.ply")
    cloud = load_cloud(tmp_path / "out.ply")
    assert_allclose(cloud.points, POINTS)
    assert_allclose(cloud.normals, normals)
    assert_array_equal(cloud.segments, SEGMENTS)


@pytest.mark.parametrize("suffix", [".pcd", ".xyz"])
def test_point_formats_round_trip(tmp_path, suffix):
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(POINTS))
    path = tmp_path / f"tool{suffix}"
    assert o3d.io.write_point_cloud(str(path), pcd)
    assert_allclose(load_cloud(path).points, POINTS, atol=1e-5)


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".off"])
def test_mesh_formats_round_trip(tmp_path, suffix):
    box = o3d.geometry.TriangleMesh.create_box(0.1, 0.02, 0.03)
    box.compute_triangle_normals()
    path = tmp_path / f"box{suffix}"
    assert o3d.io.write_triangle_mesh(str(path), box)
    cloud = load_cloud(path)
    assert len(cloud.points) == 8
    assert len(cloud.faces) == 12
    assert_allclose(cloud.points.max(axis=0), [0.1, 0.02, 0.03], atol=1e-6)
    sampled = sample_surface(cloud, 2000, seed=1)
    assert sampled.points.shape == (2000, 3)
    assert_allclose(sampled.points.max(axis=0), [0.1, 0.02, 0.03], atol=2e-3)


def test_sample_surface_is_seeded():
    cloud = Cloud(POINTS, faces=FACES)
    assert_array_equal(sample_surface(cloud, 100, seed=3).points,
                       sample_surface(cloud, 100, seed=3).points)


def test_missing_file(tmp_path):
    with pytest.raises(PtoolError, match="nothere.ply: file not found"):
        load_cloud(tmp_path / "nothere.ply")


def test_empty_file(tmp_path):
    (tmp_path / "empty.ply").write_bytes(b"")
    with pytest.raises(PtoolError, match="empty.ply: file is empty"):
        load_cloud(tmp_path / "empty.ply")


def test_unknown_extension(tmp_path):
    (tmp_path / "tool.dxf").write_text("0\nSECTION\n")
    with pytest.raises(PtoolError, match=r"tool.dxf: unknown extension '\.dxf'"):
        load_cloud(tmp_path / "tool.dxf")


def test_nan_coordinates(tmp_path):
    bad = POINTS.copy()
    bad[7, 1] = np.nan
    write_ply(tmp_path / "nan.ply", text=True, points=bad)
    with pytest.raises(PtoolError, match="nan.ply: 1 of 50 points have NaN"):
        load_cloud(tmp_path / "nan.ply")


@pytest.mark.parametrize("text", [True, False])
def test_truncated_ply(tmp_path, text):
    path = tmp_path / "cut.ply"
    write_ply(path, text)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(PtoolError, match="cut.ply: cannot read PLY"):
        load_cloud(path)


def test_garbage_pcd(tmp_path):
    (tmp_path / "junk.pcd").write_text("this is not a point cloud\n")
    with pytest.raises(PtoolError, match="junk.pcd: no points"):
        load_cloud(tmp_path / "junk.pcd")


def test_mesh_without_faces_cannot_be_sampled():
    with pytest.raises(PtoolError, match="no faces"):
        sample_surface(Cloud(POINTS), 10)


def test_cli_reports_one_line_without_traceback(venv_bin):
    result = subprocess.run([str(venv_bin / "ptool"), "notebook", "no_such_notebook"],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert "no such notebook" in result.stderr
    assert "Traceback" not in result.stderr
