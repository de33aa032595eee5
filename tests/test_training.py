"""Learning steps: calibration on ToolWeb-like tables, reuse of finished runs, balancing."""
import numpy as np
import pandas as pd
import pytest

from ptool.learning.gp import TaskFunction
from ptool.geometry.ptool import VECTOR_LOWER, VECTOR_NAMES, VECTOR_UPPER
from ptool.errors import PtoolError
from ptool.assessment.choice import Check
from ptool.learning.stage import (balanced_set, calibrate, checked_candidates, checked_trials,
                                  gp_settings, load_checks, ptool_keys, save_checks,
                                  simulate_reusing, task_model, training_values)


def ptool_table(n, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(VECTOR_LOWER, VECTOR_UPPER, (n, 21))
    X[:, :14] = rng.uniform(0.01, 0.1, (n, 14))
    table = pd.DataFrame(X, columns=list(VECTOR_NAMES))
    table["grasp_kind"] = "superquadric"
    table["action_kind"] = "superquadric"
    return table


def test_calibration_uses_each_tools_best_ptool():
    table = ptool_table(40)
    table["cloud"] = np.repeat([f"tool{i}" for i in range(8)], 5)
    best = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8])
    values = np.repeat(best, 5) - np.tile(np.linspace(0, 0.05, 5)[::-1], 8) + 0.05
    sim = pd.DataFrame({"value": values}, index=table.index)
    sim.iloc[3, 0] = np.nan                                   # a failed p-tool: value 0
    labels = pd.DataFrame({"tool": [f"tool{i}" for i in range(8)],
                           "rating": [1, 1, 2, 2, 3, 3, 4, 4]})
    cal, truth = calibrate(table, sim, labels, steps=50)
    assert cal.metric1 == pytest.approx(1.0)
    np.testing.assert_allclose(cal.best_values, best + 0.05)
    assert truth.tolist() == [1, 1, 2, 2, 3, 3, 4, 4]
    assert 0.25 < cal.thresholds[0] < 0.35 and 0.65 < cal.thresholds[2] < 0.75


def test_failed_ptools_train_as_zero():
    assert training_values(pd.DataFrame({"value": [0.5, np.nan]})).tolist() == [0.5, 0.0]


def test_finished_runs_are_reused_not_rerun(tmp_path):
    table = ptool_table(6)
    done = pd.DataFrame({"value": np.arange(6.0), "n_failed": 0, "key": ptool_keys(table)})
    again = simulate_reusing(table.iloc[::-1], "hammering_nail", [done], tmp_path / "none")
    assert again.value.tolist() == [5.0, 4.0, 3.0, 2.0, 1.0, 0.0]
    assert not (tmp_path / "none").exists()                   # nothing was simulated


def test_new_ptools_are_simulated_beside_reused_ones(tmp_path):
    table = ptool_table(3)
    done = pd.DataFrame({"value": [7.0], "n_failed": [0], "key": ptool_keys(table.iloc[:1])})
    result = simulate_reusing(table, "hammering_nail", [done], tmp_path / "sim", trials=1,
                              scheduler="sync", progress=False, on_invalid="fail")
    assert result.value.iloc[0] == 7.0
    assert result.key.tolist() == ptool_keys(table).tolist()
    assert (tmp_path / "sim").is_dir()


def test_balanced_set_and_model():
    first, pool = ptool_table(40, 1), ptool_table(400, 2)
    y = first["grasp_a3_m"].to_numpy() * 10
    first_sim = pd.DataFrame({"value": y}, index=first.index)
    gp = TaskFunction(optimize=False, length_scale=2.0).fit(first[list(VECTOR_NAMES)].to_numpy(), y)
    thresholds = tuple(np.quantile(y, [0.25, 0.5, 0.75]))
    chosen, ratings = balanced_set(first, first_sim, pool, gp, thresholds, 80, seed=0)
    assert len(chosen) == 80 and np.bincount(ratings, minlength=5)[1:].min() >= 5
    assert len(chosen.merge(first, on=list(VECTOR_NAMES))) > 0  # simulated p-tools come first
    model = task_model("hammering_nail", gp, thresholds, first, first_sim, 1)
    assert model.check_candidates == 1
    np.testing.assert_allclose(model.ideal_vector, first.iloc[int(np.argmax(y))][list(VECTOR_NAMES)].to_numpy(dtype=float))


def test_each_task_fits_with_its_own_length_scale_floor():
    X = np.random.default_rng(0).normal(size=(100, 3))
    y = np.sin(3 * X[:, 0])            # varies within one std: the fit finds a length-scale of 0.9
    floors = {"hammering_nail": 0.01, "scooping_grains": 3.0}
    free, smooth = (TaskFunction(random_state=0, n_threads=1,
                                 **gp_settings({"max_iter": 50}, floors, t)).fit(X, y)
                    for t in floors)
    assert free.theta_[1:-1].min() < np.log(3.0) - 0.5
    assert smooth.theta_[1:-1].min() >= np.log(3.0) - 1e-9
    with pytest.raises(PtoolError, match="floor has no value for task 'rolling_dough'"):
        gp_settings({}, floors, "rolling_dough")


def test_a_task_missing_from_a_per_task_setting_is_named():
    assert checked_candidates({"lifting_pancake": 20}, "lifting_pancake") == 20
    assert checked_trials({"rolling_dough": 3}, "rolling_dough") == 3
    with pytest.raises(PtoolError, match="check_candidates has no value for task 'cutting"):
        checked_candidates({}, "cutting_lasagna")
    with pytest.raises(PtoolError, match="check_trials has no value .*1: trial 0 alone"):
        checked_trials({"hammering_nail": 1}, "rolling_dough")


def test_saved_checks_come_back_only_for_the_same_ptool_and_seed(tmp_path):
    scans = ptool_table(6)
    checked = {1: Check(0.25, ""), 4: Check(0.0, "simulation failed (timeout)")}
    path = tmp_path / "checks.parquet"
    save_checks(checked, scans, 3, path)
    assert load_checks(path, scans, 3) == checked
    assert load_checks(path, scans, 0) == {}                    # another seed's runs
    moved = scans.copy()
    moved.loc[4, VECTOR_NAMES[0]] += 0.01                       # row 4 is now another p-tool
    assert load_checks(path, moved, 3) == {1: checked[1]}
    assert load_checks(path, scans.drop(index=1), 3) == {4: checked[4]}
    assert load_checks(tmp_path / "none.parquet", scans, 3) == {}
    save_checks({}, scans, 3, path)                             # k = 0: nothing checked
    assert load_checks(path, scans, 3) == {}


def test_ptool_keys_are_the_ones_earlier_runs_wrote():
    row = {name: 0.1 * (i + 1) - 1.0 for i, name in enumerate(VECTOR_NAMES)}
    table = pd.DataFrame([dict(row, grasp_kind="superquadric", action_kind="superparaboloid")])
    # written by the row-wise version of stop 46: checks and chunks on disk carry such keys
    assert ptool_keys(table).iloc[0] == "67a0de4b27e2c8bb3613da5d39bf3ec305141e51"
    swapped = table.assign(grasp_kind="superparaboloid", action_kind="superquadric")
    assert ptool_keys(swapped).iloc[0] != ptool_keys(table).iloc[0]
    with pytest.raises(PtoolError, match="kind"):
        ptool_keys(table.assign(action_kind=None))
