"""Everyday robustness: flat tools, outputs that never lose a user's data, one task's failure
kept to itself, and simulation chunks keyed by everything that changes a run."""
import os

from pathlib import Path

import numpy as np
import pytest

from ptool.sim import batch
from ptool.cli import main
from ptool.errors import PtoolError
from ptool.learning.gp import TaskFunction
from ptool.io import Cloud, atomic_write, check_output, load_cloud, save_ply
from ptool.geometry.segmentation import estimate_normals
from ptool.tasks import TASKS
from model_tools import small_models


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    return small_models(tmp_path_factory.mktemp("models"), 40)


def sheet(n=300, thickness=0.0, seed=0):
    """(n, 3) points of a 20 x 4 cm sheet in the z = 0 plane (a one-sided scan of a spatula)."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.02, 0.02, n),
                            thickness * rng.standard_normal(n)])


# ----------------------------------------------------------------------------- flat tools

@pytest.mark.parametrize("thickness", [0.0, 1e-5])
def test_normals_of_a_flat_sheet_are_unit_and_face_one_side(thickness):
    normals = estimate_normals(sheet(thickness=thickness))
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.abs(normals[:, 2]), 1.0, atol=1e-3)
    assert len(np.unique(np.sign(normals[:, 2]))) == 1


def test_flat_sheet_is_assessed(tmp_path, capsys, models):
    path = tmp_path / "sheet.ply"
    save_ply(Cloud(sheet()), path)
    code = main(["assess", str(path), "--task", "all", "--mass", "0.1", "--models", str(models)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert out.count("rating") == len(TASKS)


def test_a_line_of_points_is_refused_with_the_reason(tmp_path, capsys, models):
    path = tmp_path / "line.ply"
    save_ply(Cloud(np.outer(np.linspace(-0.1, 0.1, 200), [1.0, 0.2, 0.0])), path)
    code = main(["assess", str(path), "--task", "hammering_nail", "--mass", "0.1",
                 "--models", str(models)])
    assert code == 2 and "lie on one line" in capsys.readouterr().err


# ----------------------------------------------------------------------------- user's data

def test_out_equal_to_the_input_is_refused_and_the_input_kept(tmp_path, capsys, models):
    path = tmp_path / "scan.ply"
    save_ply(Cloud(sheet(), segments=np.arange(300) % 2), path)
    before = path.read_bytes()
    for out in (path, tmp_path / "." / "scan.ply"):
        code = main(["assess", str(path), "--task", "hammering_nail", "--mass", "0.1",
                     "--models", str(models), "--out", str(out)])
        assert code == 2 and "is the input file" in capsys.readouterr().err
    assert path.read_bytes() == before


def test_out_with_task_all_may_not_hit_the_input(tmp_path, capsys, models):
    path = tmp_path / "x_lifting_pancake.ply"
    save_ply(Cloud(sheet()), path)
    code = main(["assess", str(path), "--task", "all", "--mass", "0.1", "--models", str(models),
                 "--out", str(tmp_path / "x.ply")])
    assert code == 2 and "is the input file" in capsys.readouterr().err


def test_ingest_out_equal_to_the_model_is_refused(tmp_path, capsys):
    path = tmp_path / "pen.ply"
    save_ply(Cloud(sheet(), faces=np.array([[0, 1, 2]])), path)
    code = main(["ingest", str(path), "--category", "pen", "--out", str(path)])
    assert code == 2 and "is the input file" in capsys.readouterr().err


@pytest.mark.parametrize("out, message", [("out.txt", "ending in .ply"), ("missing/out.ply", "does not exist"),
                                          ("folder.ply", "is a folder")])
def test_bad_outputs_are_refused(tmp_path, out, message):
    (tmp_path / "folder.ply").mkdir()
    with pytest.raises(PtoolError, match=message):
        check_output(tmp_path / out, [tmp_path / "in.ply"])


def test_interrupted_write_leaves_the_old_file_whole(tmp_path):
    path = tmp_path / "scan.ply"
    save_ply(Cloud(sheet()), path)
    before = path.read_bytes()
    with pytest.raises(KeyboardInterrupt):
        with atomic_write(path) as tmp:
            tmp.write_bytes(before[:100])
            raise KeyboardInterrupt
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.ply"]


def test_atomic_write_replaces_with_ordinary_permissions(tmp_path):
    path = tmp_path / "a.txt"
    with atomic_write(path) as tmp:
        tmp.write_text("new")
    mask = os.umask(0)
    os.umask(mask)
    assert path.read_text() == "new" and (path.stat().st_mode & 0o777) == 0o666 & ~mask


def test_unwritable_folder_is_a_clear_error(tmp_path):
    with pytest.raises(PtoolError, match="cannot write"):
        with atomic_write(tmp_path / "nowhere" / "a.ply"):
            pass


def test_a_folder_as_the_cloud_says_so(tmp_path):
    with pytest.raises(PtoolError, match="is a folder"):
        load_cloud(tmp_path)


@pytest.mark.parametrize("values, ok", [([0.0, 1.0, 2.0], True), ([0.5, 1.0, 2.0], False),
                                        ([np.nan, 1.0, 2.0], False)])
def test_float_segment_ids_must_be_whole(tmp_path, values, ok):
    from plyfile import PlyData, PlyElement

    vertex = np.zeros(3, [("x", "f4"), ("y", "f4"), ("z", "f4"), ("segm", "f4")])
    vertex["x"], vertex["segm"] = [0, 1, 2], values
    path = tmp_path / "segm.ply"
    PlyData([PlyElement.describe(vertex, "vertex")]).write(str(path))
    if ok:
        np.testing.assert_array_equal(load_cloud(path).segments, [0, 1, 2])
    else:
        with pytest.raises(PtoolError, match="not whole numbers"):
            load_cloud(path)


OFF = "OFF\n# a tetrahedron\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n4 0 1 3 2 9 9 9\n"


def test_off_is_read_with_polygons_fanned(tmp_path):
    path = tmp_path / "t.off"
    path.write_text(OFF)
    cloud = load_cloud(path)
    np.testing.assert_array_equal(cloud.points, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_array_equal(cloud.faces, [[0, 1, 2], [0, 1, 3], [0, 3, 2]])


@pytest.mark.parametrize("text, message", [
    (OFF.replace("3 0 1 2", "\xd7 0 1 2"), "non-ASCII"),      # crashed Open3D's reader
    (OFF.replace("3 0 1 2", "3 0 1 7"), "outside 0..3"),
    (OFF.replace("4 2 0", "4 9 0"), "data lines"),
    (OFF.replace("OFF", "OOPS"), "header keyword"),
    (OFF.replace("1 0 0\n", "1 x 0\n"), "could not convert")])
def test_corrupt_off_is_refused(tmp_path, text, message):
    path = tmp_path / "t.off"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(PtoolError, match=message):
        load_cloud(path)


# ----------------------------------------------------------------------------- notes left open

def test_one_failed_task_keeps_the_others_ratings(tmp_path, models, monkeypatch):
    from ptool.evaluation import rating as predict

    path = tmp_path / "sheet.ply"
    save_ply(Cloud(sheet(120)), path)
    item = ("set", "sheet", str(path), 0.1, TASKS, str(models), False, 0)
    good = {r["task"]: r for r in predict._assess_one(item)[0]}
    real_choose = predict.choose

    def choose(cands, model, seed):
        if model.task == "rolling_dough":
            raise PtoolError("no p-tool fits this task")
        return real_choose(cands, model, seed)

    monkeypatch.setattr(predict, "choose", choose)
    rows = {r["task"]: r for r in predict._assess_one(item)[0]}
    assert rows["rolling_dough"]["ours"] == 1 and "no p-tool" in rows["rolling_dough"]["error"]
    for task in set(TASKS) - {"rolling_dough"}:
        assert rows[task]["ours"] == good[task]["ours"] and rows[task]["error"] == ""
    rows, descriptors, error = predict._assess_one(item)
    assert descriptors is not None and error == ""     # ScW still gets the tool's descriptors


def test_chunk_digest_covers_worlds_aggregation_tasks_and_pybullet(monkeypatch):
    root = Path(batch.__file__).parents[1]
    names = {p.relative_to(root).as_posix()
             for task in TASKS for p in batch.simulation_sources(task)}
    assert {"sim/batch.py", "tasks.py", "sim/run.py", "geometry/ptool.py",
            "geometry/superquadric.py", "sim/world.py", "sim/tool_body.py", "sim/placement.py",
            "sim/hammering.py", "sim/lifting.py", "sim/rolling.py", "sim/cutting.py",
            "sim/scooping.py"} <= names
    assert "reporting/scenes.py" not in names and "assessment/assess.py" not in names
    before = batch.code_fingerprint("rolling_dough")
    import importlib.metadata

    real = importlib.metadata.version
    monkeypatch.setattr(importlib.metadata, "version",
                        lambda name: "0.0" if name == "pybullet" else real(name))
    assert batch.code_fingerprint("rolling_dough") != before


def test_a_tasks_chunk_digest_leaves_out_the_other_worlds():
    root = Path(batch.__file__).parents[1]
    names = {p.relative_to(root).as_posix() for p in batch.simulation_sources("hammering_nail")}
    assert {"sim/hammering.py", "sim/world.py", "sim/batch.py", "sim/placement.py"} <= names
    assert not names & {"sim/lifting.py", "sim/rolling.py", "sim/cutting.py", "sim/scooping.py"}
    assert batch.code_fingerprint("hammering_nail") != batch.code_fingerprint("lifting_pancake")


def test_task_function_factor_is_cached_and_a_bad_cache_recomputed(tmp_path, monkeypatch):
    from ptool.learning import gp as gp_module

    monkeypatch.setenv("PTOOL_CACHE_DIR", str(tmp_path / "cache"))
    rng = np.random.default_rng(1)
    X = rng.uniform(0, 1, (30, 3))
    TaskFunction(optimize=False).fit(X, X[:, 0]).save(tmp_path / "m.npz")
    first = TaskFunction.load(tmp_path / "m.npz")
    cached = sorted((tmp_path / "cache").iterdir())
    assert {p.name.split(".", 1)[1] for p in cached} == {"U.npy", "alpha.npy"}
    calls = []
    monkeypatch.setattr(gp_module, "_factorise", lambda *a: calls.append(1) or (None, None))
    second = TaskFunction.load(tmp_path / "m.npz")
    assert calls == []
    Xq = rng.uniform(0, 1, (5, 3))
    for a, b in zip(first.predict(Xq, return_std=True), second.predict(Xq, return_std=True)):
        np.testing.assert_array_equal(a, b)
    monkeypatch.undo()
    monkeypatch.setenv("PTOOL_CACHE_DIR", str(tmp_path / "cache"))
    for path in cached:
        path.write_bytes(b"not a cache")
    third = TaskFunction.load(tmp_path / "m.npz")
    np.testing.assert_array_equal(first.predict(Xq), third.predict(Xq))
