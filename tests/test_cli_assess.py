"""`ptool assess` on malformed input: one clear line and a non-zero exit (or a clear note
where it can go on), never a traceback."""
import json

import numpy as np
import pytest
from plyfile import PlyData, PlyElement

from ptool.cli import main
from ptool.io import Cloud, save_ply
from ptool.tasks import TASKS
from model_tools import small_models


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """A folder with a small task model for every task."""
    return small_models(tmp_path_factory.mktemp("models"), 60)


def stick(n=2000, seed=0):
    rng = np.random.default_rng(seed)
    t, z = rng.uniform(0, 2 * np.pi, n), rng.uniform(-0.15, 0.15, n)
    return np.column_stack([0.01 * np.cos(t), 0.01 * np.sin(t), z])


def write(path, points):
    save_ply(Cloud(np.asarray(points, dtype=np.float64)), path)
    return path


def run(capsys, *args):
    code = main(["assess", *map(str, args)])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def expect_error(capsys, args, message):
    code, _, err = run(capsys, *args)
    assert code != 0
    assert err.count("\n") == 1 and message in err, err


def bad_clouds(tmp_path):
    ply_nan = stick()
    ply_nan[5] = np.nan
    ply_inf = stick()
    ply_inf[7, 2] = np.inf
    truncated = write(tmp_path / "truncated.ply", stick())
    truncated.write_bytes(truncated.read_bytes()[:300])
    (tmp_path / "empty.ply").write_bytes(b"")
    (tmp_path / "garbage.ply").write_bytes(b"\x00\x01not a ply at all")
    (tmp_path / "tool.dxf").write_text("0\nSECTION\n")
    (tmp_path / "nofaces.obj").write_text("".join(f"v {x} {y} {z}\n" for x, y, z in stick(8)))
    vertex = np.empty(0, dtype=[("x", "f4"), ("y", "f4"), ("z", "f4")])
    PlyData([PlyElement.describe(vertex, "vertex")]).write(str(tmp_path / "zero.ply"))
    return {
        "missing": (tmp_path / "nothere.ply", "file not found"),
        "empty file": (tmp_path / "empty.ply", "file is empty"),
        "no points": (tmp_path / "zero.ply", "no points"),
        "one point": (write(tmp_path / "one.ply", [[0, 0, 0]]), "at least 10"),
        "all equal": (write(tmp_path / "same.ply", np.ones((50, 3))), "all points coincide"),
        "nan": (write(tmp_path / "nan.ply", ply_nan), "NaN or infinite"),
        "inf": (write(tmp_path / "inf.ply", ply_inf), "NaN or infinite"),
        "truncated": (truncated, "cannot read PLY"),
        "unreadable": (tmp_path / "garbage.ply", "cannot read PLY"),
        "unknown extension": (tmp_path / "tool.dxf", "unknown extension"),
        "mesh without faces": (tmp_path / "nofaces.obj", "vertices without faces"),
        "absurd size": (write(tmp_path / "huge.ply", stick() * 1e7), "too large even in millimetres"),
    }


@pytest.mark.parametrize("case", ["missing", "empty file", "no points", "one point", "all equal",
                                  "nan", "inf", "truncated", "unreadable", "unknown extension",
                                  "mesh without faces", "absurd size"])
def test_bad_cloud(case, tmp_path, capsys, models):
    path, message = bad_clouds(tmp_path)[case]
    expect_error(capsys, [path, "--task", "hammering_nail", "--mass", 0.3, "--models", models],
                 message)


@pytest.mark.parametrize("mass", ["-0.2", "0", "250", "nan"])
def test_bad_mass(mass, tmp_path, capsys, models):
    path = write(tmp_path / "stick.ply", stick())
    expect_error(capsys, [path, "--task", "hammering_nail", "--mass", mass, "--models", models],
                 "mass")


def test_workers_below_one_is_refused_and_one_gives_what_two_give(tmp_path, capsys, models):
    path = write(tmp_path / "stick.ply", stick())
    args = [path, "--task", "all", "--mass", 0.3, "--models", models, "--json"]
    expect_error(capsys, args + ["--workers", 0], "at least 1 process")
    one, two = (json.loads(run(capsys, *args, "--workers", w)[1]) for w in (1, 2))
    assert one == two


def test_unknown_task(tmp_path, capsys, models):
    path = write(tmp_path / "stick.ply", stick())
    expect_error(capsys, [path, "--task", "juggling", "--mass", 0.3], "invalid choice")


def test_missing_and_corrupted_models(tmp_path, capsys, models):
    path = write(tmp_path / "stick.ply", stick())
    expect_error(capsys, [path, "--task", "hammering_nail", "--mass", 0.3, "--models",
                          tmp_path / "nomodels"], "no model for task")
    broken = tmp_path / "broken"
    broken.mkdir()
    for f in models.iterdir():
        (broken / f.name).write_bytes(f.read_bytes())
    (broken / "hammering_nail.npz").write_bytes(b"garbage")
    expect_error(capsys, [path, "--task", "hammering_nail", "--mass", 0.3, "--models", broken],
                 "not a valid task-function file")


def test_millimetres_are_converted_with_a_note(tmp_path, capsys, models):
    path = write(tmp_path / "mm.ply", stick() * 1000)
    code, out, _ = run(capsys, path, "--task", "rolling_dough", "--mass", 0.3, "--models", models)
    assert code == 0 and "millimetres" in out and "rating" in out


def test_two_million_points_are_downsampled_and_json_has_every_field(tmp_path, capsys, models):
    path = write(tmp_path / "big.ply", stick(2_000_000))
    code, out, _ = run(capsys, path, "--task", "all", "--mass", 0.3, "--models", models, "--json",
                       "--out", tmp_path / "coloured.ply")
    assert code == 0
    result = json.loads(out)
    assert set(result) == set(TASKS)
    fields = {"rating", "value", "std", "grasp_indices", "action_indices", "grasp_center_m",
              "grasp_axis", "action_center_m", "action_direction", "quaternion_xyzw", "notes"}
    assert fields <= set(result["hammering_nail"])
    assert any("downsampled" in n for n in result["hammering_nail"]["notes"])
    assert (tmp_path / "coloured_hammering_nail.ply").is_file()
