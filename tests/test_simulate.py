"""Task simulations: physically sensible orderings, determinism, refusals, failures."""
import numpy as np
import pandas as pd
import pytest

from ptool.errors import PtoolError
from ptool.geometry.ptool import VECTOR_NAMES, PTool
from ptool.sim import hammering, world
from ptool.sim.batch import simulate_many
from ptool.sim.placement import placement
from ptool.sim.run import simulate, simulate_run
from ptool.sim.tool_body import tool_geometry
from ptool.tasks import TASKS
from sim_tools import (BLADE, BOTTLE, BOWL, FLAT, FORK, HAMMER, MUG, PIN, STICK)

ORDERINGS = [
    # task, better tool, worse tool, kinds of the better tool's parts
    ("hammering_nail", HAMMER, STICK, "superquadric"),
    ("lifting_pancake", BLADE, BOTTLE, "superquadric"),  # SPATULA's 4 mm square edge: a pinch
    ("rolling_dough", PIN, FORK, "superquadric"),
    ("cutting_lasagna", BLADE, MUG, "superquadric"),
    ("scooping_grains", BOWL, FLAT, "superparaboloid"),
]


@pytest.mark.parametrize("task,good,bad,kind", ORDERINGS, ids=[o[0] for o in ORDERINGS])
def test_better_tool_scores_higher(task, good, bad, kind):
    g = simulate(good, task, seed=0, trials=2, action_kind=kind)
    b = simulate(bad, task, seed=0, trials=2)
    assert g.ok
    bad_value = b.value if b.ok else 0.0  # a failed worse tool counts as the worst score
    assert g.value > bad_value, (g, b)


def test_hammer_drives_nail_millimetres():
    r = simulate(HAMMER, "hammering_nail", trials=1)
    assert 0.002 < r.value < hammering.NAIL_TRAVEL_M


def test_same_seed_same_value_and_trials_differ():
    a = simulate(PIN, "rolling_dough", seed=3, trials=2)
    b = simulate(PIN, "rolling_dough", seed=3, trials=2)
    assert a.values == b.values
    assert a.values[0] != a.values[1]  # fresh random dough heights per trial
    c = simulate(PIN, "rolling_dough", seed=4, trials=1)
    assert c.values[0] != a.values[0]
    np.testing.assert_allclose(a.value, np.mean(a.values))


@pytest.mark.parametrize("bad,msg", [
    (np.zeros(20), "21 numbers"),
    (np.r_[HAMMER, 0, 0, 0, 0], "25 numbers"),
    (np.where(np.arange(21) == 3, np.nan, HAMMER), "NaN"),
    (np.where(np.arange(21) == 20, 5.0, HAMMER), "mass_kg = 5 is outside"),
    (np.where(np.arange(21) == 0, -0.1, HAMMER), "grasp_a1_m = -0.1 is outside"),
    ("not a p-tool", "21 numbers"),
])
def test_malformed_or_out_of_range_refused(bad, msg):
    with pytest.raises(PtoolError, match=msg):
        simulate(bad, "hammering_nail")


def test_unknown_task_kind_and_trials_refused():
    with pytest.raises(PtoolError, match="unknown task"):
        simulate(HAMMER, "juggling")
    with pytest.raises(PtoolError, match="kind"):
        simulate(HAMMER, "hammering_nail", action_kind="torus")
    with pytest.raises(PtoolError, match="trials"):
        simulate(HAMMER, "hammering_nail", trials=0)


def test_tasks_listed():
    assert TASKS == ("hammering_nail", "lifting_pancake", "rolling_dough", "cutting_lasagna",
                     "scooping_grains")


def _explode(c, geom, rng, jitter=1.0, visual=False):
    raise world.Unstable("boom")


def _crash(c, geom, rng, jitter=1.0, visual=False):
    raise RuntimeError("solver died")


def _nan(c, geom, rng, jitter=1.0, visual=False):
    return float("nan"), "", {}


@pytest.mark.parametrize("fake,reason", [(_explode, "unstable physics"),
                                         (_crash, "error: RuntimeError"),
                                         (_nan, "unstable physics")])
def test_exploding_run_is_a_failed_run_not_a_crash(monkeypatch, tmp_path, fake, reason):
    monkeypatch.setattr(hammering, "run", fake)
    r = simulate_run(HAMMER, "hammering_nail")
    assert not r.ok and np.isnan(r.value) and r.reason.startswith(reason)
    df = simulate_many([HAMMER, STICK], "hammering_nail", trials=2, out_dir=tmp_path,
                       chunk_size=1, scheduler="sync", progress=False)
    assert (df["n_failed"] == 2).all() and df["value"].isna().all()
    assert df["reasons"].str.startswith(reason).all()


def test_real_explosion_is_recorded(tmp_path):
    """A feather-light tool rammed into the dough by 100 N: whatever the physics does, the batch
    records a value or a failure with its reason, never an exception."""
    feather = PIN.copy()
    feather[20] = 0.001
    df = simulate_many([feather, PIN], "rolling_dough", trials=1, out_dir=tmp_path,
                       chunk_size=1, scheduler="sync", progress=False)
    row = df.iloc[0]
    assert np.isfinite(row["value"]) or row["reasons"] != ""


def test_batch_refuses_invalid_or_records_it(tmp_path):
    bad = HAMMER.copy()
    bad[7] = 0.9  # action scale above 0.25 m
    with pytest.raises(PtoolError, match="p-tool 1"):
        simulate_many([HAMMER, bad], "hammering_nail", out_dir=tmp_path / "a", scheduler="sync")
    df = simulate_many([HAMMER, bad], "hammering_nail", trials=1, out_dir=tmp_path / "b",
                       scheduler="sync", on_invalid="fail", progress=False)
    assert np.isfinite(df["value"].iloc[0]) and np.isnan(df["value"].iloc[1])
    assert df["reasons"].iloc[1].startswith("invalid p-tool")


def test_batch_matches_simulate_and_keeps_labels(tmp_path):
    table = pd.DataFrame([HAMMER, STICK], columns=list(VECTOR_NAMES),
                         index=pd.Index(["hammer", "stick"], name="name"))
    table["grasp_kind"] = "superquadric"
    table["action_kind"] = "superquadric"
    df = simulate_many(table, "hammering_nail", trials=2, out_dir=tmp_path, scheduler="sync",
                       progress=False)
    assert list(df.index) == ["hammer", "stick"] and df.index.name == "name"
    r = simulate(HAMMER, "hammering_nail", trials=2)
    np.testing.assert_allclose([df.loc["hammer", "value_0"], df.loc["hammer", "value_1"]], r.values)
    with pytest.raises(PtoolError, match="different run"):
        simulate_many(table, "hammering_nail", trials=3, out_dir=tmp_path, scheduler="sync")
    again = simulate_many(table.iloc[:1], "hammering_nail", trials=1, out_dir=tmp_path,
                          scheduler="sync", progress=False, on_mismatch="restart")
    assert list(again.index) == ["hammer"] and "value_1" not in again.columns


def test_batch_refuses_chunks_without_a_manifest(tmp_path):
    """A chunk folder restored without its manifest (DVC ignores manifests) may be another
    run's: refused, or restarted."""
    simulate_many([HAMMER], "hammering_nail", trials=1, out_dir=tmp_path, scheduler="sync",
                  progress=False)
    chunk = tmp_path / "chunk_00000.parquet"
    pd.read_parquet(chunk).assign(value=-1.0).to_parquet(chunk)
    (tmp_path / "manifest.json").unlink()
    with pytest.raises(PtoolError, match="no manifest"):
        simulate_many([HAMMER], "hammering_nail", trials=1, out_dir=tmp_path, scheduler="sync")
    again = simulate_many([HAMMER], "hammering_nail", trials=1, out_dir=tmp_path,
                          scheduler="sync", progress=False, on_mismatch="restart")
    np.testing.assert_allclose(again["value"], [simulate(HAMMER, "hammering_nail", trials=1).value])


def test_batch_runs_again_a_chunk_its_manifest_does_not_vouch_for(tmp_path):
    """A chunk that is not the one the manifest recorded (another checkout's, left beside a
    manifest DVC does not track) is simulated again; the others are kept."""
    simulate_many([HAMMER, STICK], "hammering_nail", trials=1, out_dir=tmp_path, chunk_size=1,
                  scheduler="sync", progress=False)
    first, second = tmp_path / "chunk_00000.parquet", tmp_path / "chunk_00001.parquet"
    pd.read_parquet(first).assign(value=-1.0).to_parquet(first)
    kept = second.stat().st_mtime_ns
    df = simulate_many([HAMMER, STICK], "hammering_nail", trials=1, out_dir=tmp_path,
                       chunk_size=1, scheduler="sync", progress=False)
    np.testing.assert_allclose(df["value"].iloc[0],
                               simulate(HAMMER, "hammering_nail", trials=1).value)
    assert second.stat().st_mtime_ns == kept


def test_ptool_object_same_as_its_vector():
    from ptool.geometry.ptool import PTool

    obj = PTool.from_vector(HAMMER)
    np.testing.assert_allclose(simulate(obj, "hammering_nail", trials=1).values,
                               simulate(HAMMER, "hammering_nail", trials=1).values)


@pytest.mark.parametrize("task", TASKS)
def test_one_placement_for_the_world_and_the_assessment(task):
    """The rotation an assessment reports (from the PTool) is the one the world uses (from its
    collision pieces); a roller's longest axis lies across the motion (y)."""
    pin = PTool.from_vector(PIN)
    rot = placement(pin, task)
    np.testing.assert_allclose(rot, placement(tool_geometry(PIN), task), atol=1e-12)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-9)
    if task == "rolling_dough":
        longest = pin.action.rotation[:, int(np.argmax(pin.action.scale))]
        assert abs((rot @ longest)[1]) == pytest.approx(1.0)
