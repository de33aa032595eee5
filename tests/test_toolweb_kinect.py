"""ToolWeb meshes scanned with a simulated Kinect: a scan per mesh, a reason per failure."""
import numpy as np

from ptool.data.kinect import simulate_kinect_scan
from ptool.data.toolweb_kinect import scan_meshes
from ptool.io import Cloud, load_cloud, save_ply


def _sphere(radius_m: float = 0.05) -> Cloud:
    import open3d as o3d

    mesh = o3d.geometry.TriangleMesh.create_sphere(radius_m, 30)
    return Cloud(np.asarray(mesh.vertices), faces=np.asarray(mesh.triangles))


def test_each_mesh_gets_its_scan_and_a_cloud_without_faces_its_reason(tmp_path):
    sphere = _sphere()
    save_ply(sphere, tmp_path / "ball.ply")
    save_ply(Cloud(sphere.points), tmp_path / "points.ply")
    meshes = {"ball": tmp_path / "ball.ply", "points": tmp_path / "points.ply",
              "missing": tmp_path / "missing.ply"}
    paths, points, errors = scan_meshes(meshes, tmp_path / "scans", seed=3, workers=1)
    assert list(paths) == ["ball"]
    assert sorted(e.split(":")[0] for e in errors) == ["missing", "points"]
    assert "needs a mesh" in next(e for e in errors if e.startswith("points"))
    scan = load_cloud(paths["ball"])
    np.testing.assert_allclose(scan.points, simulate_kinect_scan(sphere, seed=3).points,
                               atol=1e-6)             # the scan of that mesh, as PLY floats
    assert points == {"ball": len(scan.points)}
    assert not (tmp_path / "scans" / "points.ply").exists()


def test_scans_do_not_depend_on_the_number_of_processes(tmp_path):
    save_ply(_sphere(0.04), tmp_path / "a.ply")
    save_ply(_sphere(0.06), tmp_path / "b.ply")
    meshes = {"a": tmp_path / "a.ply", "b": tmp_path / "b.ply"}
    one, _, _ = scan_meshes(meshes, tmp_path / "one", workers=1)
    two, _, _ = scan_meshes(meshes, tmp_path / "two", workers=2)
    for tool in meshes:
        assert (one[tool].read_bytes() == two[tool].read_bytes())
