"""Fidelity statistics: best value per tool against people's ratings."""
import numpy as np
import pandas as pd
import pytest

from ptool.errors import PtoolError
from ptool.sim.fidelity import best_per_tool, fidelity

RATINGS = pd.DataFrame({"tool": ["a_1", "a_2", "b_1", "c_1"], "rating": [4, 3, 2, 1],
                        "category": ["a", "a", "b", "c"]})


def test_best_per_tool_takes_max_and_failed_is_floor():
    best = best_per_tool([0.2, np.nan, 0.5, np.nan], ["x", "x", "y", "z"], floor=0.0)
    assert best.to_dict() == {"x": 0.2, "y": 0.5, "z": 0.0}


def test_perfect_ranking_and_edges():
    values = [1.0, 0.2, 0.7, np.nan, 0.1]
    tools = ["a_1", "a_1", "a_2", "b_1", "c_1"]
    f = fidelity(values, tools, RATINGS, (0.0, 1.0))
    assert f["n_tools"] == 4
    # tools a_1 1.0 > a_2 0.7 > c_1 0.1 > b_1 0 (failed): b_1 and c_1 swap against the ratings
    assert f["spearman_per_tool"] == pytest.approx(0.8)
    assert f["at_ceiling"] == 0.25 and f["at_floor"] == 0.25
    assert list(f["categories"]) == ["a", "b", "c"]
    assert f["categories"]["a"] == {"n": 2, "rating": 3.5, "value": 0.85}
    assert f["spearman_per_category"] == pytest.approx(0.5)


def test_constant_values_have_no_correlation_and_unrated_tools_are_ignored():
    f = fidelity([0.3, 0.3, 0.3, 9.0], ["a_1", "a_2", "b_1", "unrated"], RATINGS, (0.0, 1.0))
    assert f["n_tools"] == 3 and f["spearman_per_tool"] is None


def test_mismatched_or_unrated_input_refused():
    with pytest.raises(PtoolError, match="differ"):
        fidelity([0.1, 0.2], ["a_1"], RATINGS, (0, 1))
    with pytest.raises(PtoolError, match="no simulated tool"):
        fidelity([0.1], ["zzz"], RATINGS, (0, 1))


def test_a_merged_report_keeps_the_tasks_not_run_again():
    from bench.bench_fidelity import merged
    old = {"n_ptools": 10, "tasks": {"a": {"v": 1}, "b": {"v": 2}}}
    new = {"n_ptools": 12, "tasks": {"b": {"v": 3}}}
    out = merged(old, new)
    assert out["tasks"] == {"a": {"v": 1}, "b": {"v": 3}}
    assert out["earlier_runs"] == ["a"] and out["n_ptools"] == 12


def test_a_task_entry_gives_each_trial_and_the_mean_of_valid_trials():
    from bench.bench_fidelity import task_entry
    ratings = RATINGS.assign(task="hammering_nail")
    runs = pd.DataFrame({"value_0": [0.04, 0.03, 0.02, 0.01], "reason_0": ["", "", "", ""],
                         "value_1": [0.02, 0.01, np.nan, 0.005],
                         "reason_1": ["", "", "stuck", ""]})
    runs["value"] = runs[["value_0", "value_1"]].mean(axis=1)
    entry = task_entry(runs, np.array(["a_1", "a_2", "b_1", "c_1"]), ratings, "hammering_nail")
    # trial 0 ranks the tools as people do; in trial 1 b_1 failed (the floor, below c_1)
    assert entry["spearman_per_tool_per_trial"] == [1.0, pytest.approx(0.8)]
    # the means 0.03, 0.02, 0.02 (b_1: its valid trial), 0.0075 tie a_2 with b_1
    assert entry["spearman_per_tool"] == pytest.approx(0.949)
    assert entry["trials"] == 2 and entry["runs"] == 8
    assert entry["run_outcomes"] == {"ok": 7, "stuck": 1}
