"""The ToolWeb validation loop: folds grouped by category, training rows by parentage, metrics."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ptool.data.labels import category
from ptool.evaluation.validation import (FoldData, fit_fold_gp, fold_metrics, gp_tools, grouped_folds,
                                         training_runs)
from ptool.geometry.ptool import VECTOR_LOWER, VECTOR_NAMES, VECTOR_UPPER
from ptool.learning.stage import KINDS, training_rows

TOOLS = [f"{c}_{i}_3dwh" for c, n in (("bottle", 5), ("hammer", 3), ("mug", 4), ("spoon", 2),
                                      ("knife", 6), ("pen", 1)) for i in range(n)]


def test_folds_keep_each_category_whole_and_balance_sizes():
    fold_of = grouped_folds(TOOLS, 3, seed=0)
    assert set(fold_of) == set(TOOLS) and set(fold_of.values()) == {0, 1, 2}
    by_category = pd.Series(fold_of).groupby([category(t) for t in fold_of]).nunique()
    assert (by_category == 1).all()
    sizes = pd.Series(fold_of).value_counts()
    assert sizes.max() - sizes.min() <= 2
    assert grouped_folds(TOOLS, 3, seed=0) == fold_of
    assert any(grouped_folds(TOOLS, 3, seed=s) != fold_of for s in range(1, 6))


def random_ptools(n, rng):
    X = VECTOR_LOWER + rng.random((n, 21)) * (VECTOR_UPPER - VECTOR_LOWER)
    table = pd.DataFrame(X, columns=list(VECTOR_NAMES))
    return table.assign(grasp_kind="superquadric", action_kind="superquadric")


def linear_task_function(rng):
    """A task function fitted, unoptimised, to 5 + x0 - x3 over 30 random p-tools."""
    from ptool.learning.gp import TaskFunction
    X = random_ptools(30, rng)[list(VECTOR_NAMES)].to_numpy()
    return TaskFunction(optimize=False).fit(X, 5.0 + X[:, 0] - X[:, 3])


def test_training_runs_know_their_parents_clouds():
    rng = np.random.default_rng(0)
    ptools = random_ptools(4, rng).assign(cloud=["a_1", "a_1", "b_1", "c_1"])
    augmented = random_ptools(3, rng).assign(parent_a=[0, 1, 2], parent_b=[2, 3, 3])
    simulated = augmented.iloc[[2, 0]].drop(columns=["parent_a", "parent_b"]).assign(value=[1.0, 2.0])
    runs = training_runs(augmented, [simulated, simulated.iloc[:1]], ptools)
    assert len(runs) == 2                                   # the same p-tool once
    assert list(runs.cloud_a) == ["b_1", "a_1"] and list(runs.cloud_b) == ["c_1", "b_1"]
    assert list(runs.value) == [1.0, 2.0]


def test_fold_task_function_learns_only_from_training_tools():
    rng = np.random.default_rng(1)
    own = random_ptools(6, rng).assign(cloud=["a_1"] * 3 + ["b_1"] * 3, value=np.arange(6.0))
    aug = random_ptools(4, rng).assign(value=10.0, cloud_a=["a_1", "a_1", "b_1", "a_1"],
                                       cloud_b=["a_1", "b_1", "b_1", "a_1"])
    data = FoldData(own, aug, pd.DataFrame({"tool": ["a_1", "b_1"], "rating": [1, 4]}))
    _, n = fit_fold_gp(data, {"a_1"}, fit_size=100, seed=0, gp_params={"optimize": False})
    assert n == 3 + 2          # a_1's own p-tools and the two samples whose parents are both a_1
    _, n = fit_fold_gp(data, {"a_1"}, fit_size=4, seed=0, gp_params={"optimize": False})
    assert n == 4
    extra = random_ptools(2, rng).assign(value=5.0)        # a trial's rows, after the subsample
    _, n = fit_fold_gp(data, {"a_1"}, fit_size=4, seed=0, gp_params={"optimize": False},
                       extra=extra)
    assert n == 4 + 2


def test_fold_metrics_score_every_method_and_pool_the_tasks():
    rows = pd.DataFrame({"task": ["t1"] * 4 + ["t2"] * 4, "fold": [0, 0, 1, 1] * 2,
                         "truth": [1, 4, 2, 3, 1, 1, 4, 4], "ours": [1, 4, 2, 3, 4, 4, 1, 1],
                         "constant": [2] * 8, "value": [0.0, 3.0, 1.0, 2.0] * 2})
    metrics = fold_metrics(rows, draws=100, seed=0)
    one = metrics[(metrics.task == "t1") & (metrics.fold == 0)].iloc[0]
    assert one.ours == pytest.approx(1.0) and one.constant == pytest.approx((8 + 5) / 18)
    pooled = metrics[(metrics.task == "pooled") & (metrics.fold == 1)].iloc[0]
    assert pooled.tools == 4 and pooled.ours == pytest.approx((1 + 1 + 0 + 0) / 4)
    assert set(metrics.task) == {"t1", "t2", "pooled"}


def test_trials_summary_scores_each_rule_and_pools_over_folds():
    from scripts.validation_trials import summary

    base = {"floor": 0.01, "tool": "a_1", "constant": 2}
    rows = [base | {"task": t, "fold": f, "k": k, "clip": clip, "support": np.inf, "truth": 1,
                    "lcb": 1 + (k > 0), "chain": 1 if clip or not f else 4, "reach": 3}
            for t in ("t1", "t2") for f in (0, 1) for k in (0.0, 1.0) for clip in (False, True)]
    rows += [base | {"task": t, "fold": f, "k": 0.0, "clip": False, "support": 0.9, "truth": 1,
                     "lcb": 2, "chain": 2, "reach": 2} for t in ("t1", "t2") for f in (0, 1)]
    table = summary(pd.DataFrame(rows)).loc[0.01]
    assert table.loc["lcb0", "pooled"] == 1.0 and table.loc["lcb1", "t1"] == pytest.approx(8 / 9, abs=1e-3)
    assert table.loc["chain0", "pooled"] == pytest.approx(0.5)       # one fold right, one wrong
    assert table.loc["chain0 clip", "pooled"] == 1.0                 # the clipped rule: both right
    assert table.loc["constant", "t2"] == pytest.approx(8 / 9, abs=1e-3)
    assert table.loc["reach1", "pooled"] == pytest.approx(5 / 9, abs=1e-3)  # 3 for a 1
    assert table.loc["chain0 s0.9", "pooled"] == pytest.approx(8 / 9, abs=1e-3)
    # 3 rules x 2 k x clipped or not, 3 rules within the support, and the constant
    assert len(table) == 16


def test_chosen_value_is_each_tools_best_predicted_mean():
    from ptool.assessment.choice import chosen_values
    rng = np.random.default_rng(2)
    gp = linear_task_function(rng)
    scans = random_ptools(12, rng).assign(cloud=["b_1"] * 5 + ["a_1"] * 7)
    chosen = chosen_values(scans, gp, "rolling_dough", 0, (0.0, 10.0))    # values well inside 0-10
    assert list(chosen.index) == ["a_1", "b_1"]
    mean = gp.predict(scans[list(VECTOR_NAMES)].to_numpy())
    assert chosen.value["b_1"] == pytest.approx(mean[:5].max())
    assert chosen.value["a_1"] == pytest.approx(mean[5:].max())
    assert (chosen["std"] > 0).all()
    assert (chosen.value == chosen.predicted).all() and (chosen.check != "").all()
    assert mean[chosen.candidate["b_1"]] == pytest.approx(mean[:5].max())


def test_the_chain_rates_the_best_simulated_of_the_top_ranked_candidates(monkeypatch):
    from ptool.assessment import choice
    rng = np.random.default_rng(2)
    gp = linear_task_function(rng)
    scans = random_ptools(6, rng).assign(cloud=["a_1"] * 3 + ["b_1"] * 3)
    simulated = pd.Series([1.0, 7.0, 9.0, np.nan, 2.0, 3.0], index=scans.index)  # 3: failed

    calls = []

    def check_many(table, task, floor, seed, pool, trials=1):
        calls.append(list(table.index))
        assert pool is not None                               # workers=2: a process pool
        value = simulated[table.index]
        return pd.DataFrame({"value": value.fillna(floor),    # a failed run: the floor
                             "reason": np.where(value.isna(), "simulation failed", "")},
                            index=table.index)

    monkeypatch.setattr(choice, "check_many", check_many)
    mean = gp.predict(scans[list(VECTOR_NAMES)].to_numpy())
    checked = {}
    chosen = choice.chosen_values(scans, gp, "rolling_dough", 2, (0.0, 10.0), workers=2,
                                  checked=checked)
    assert len(calls[0]) == 4 and set(checked) == set(calls[0])   # the top 2 of each tool
    again = choice.chosen_values(scans, gp, "rolling_dough", 2, (0.0, 10.0), workers=2,
                                 checked=checked)
    assert len(calls) == 1                                    # every check came from the cache
    pd.testing.assert_frame_equal(again, chosen)
    for tool, rows in (("a_1", [0, 1, 2]), ("b_1", [3, 4, 5])):
        top = [rows[i] for i in np.argsort(-mean[rows], kind="stable")[:2]]
        best = max((i for i in top if np.isfinite(simulated[i])), key=lambda i: simulated[i])
        assert chosen.candidate[tool] == best and chosen.value[tool] == simulated[best]
        assert chosen.predicted[tool] == pytest.approx(mean[best]) and chosen.check[tool] == ""


def test_chosen_value_never_leaves_the_score_range():
    """A task function can extrapolate past what any run scores; the chain's value cannot."""
    from ptool.learning.gp import TaskFunction
    from ptool.assessment.choice import chosen_values
    rng = np.random.default_rng(2)
    X = random_ptools(30, rng)[list(VECTOR_NAMES)].to_numpy()
    scans = random_ptools(6, rng).assign(cloud=["a_1"] * 3 + ["b_1"] * 3)
    for y, clipped in ((np.full(30, 4.0), 1.0), (np.full(30, -4.0), 0.0)):
        gp = TaskFunction(optimize=False).fit(X, y + 0.01 * X[:, 0])
        assert np.all(np.abs(gp.predict(scans[list(VECTOR_NAMES)].to_numpy())) > 1.0)
        assert list(chosen_values(scans, gp, "cutting_lasagna", 0, (0.0, 1.0)).value) == [clipped, clipped]


def test_chain_thresholds_separate_the_chosen_values_by_label():
    from ptool.learning.calibration import ratings_from_thresholds
    from ptool.learning.stage import chain_calibration
    values = pd.Series({"a_1": 0.1, "b_1": 0.2, "c_1": 1.1, "d_1": 1.3, "e_1": 5.0})
    labels = pd.DataFrame({"tool": ["a_1", "b_1", "c_1", "d_1", "e_1", "z_1"],
                           "rating": [1, 1, 2, 3, 4, 4]})
    cal, truth = chain_calibration(values, labels)
    assert list(truth) == [1, 1, 2, 3, 4]                   # z_1 has no chosen value
    assert cal.metric1 == pytest.approx(1.0)
    assert list(ratings_from_thresholds(values.to_numpy(), cal.thresholds)) == [1, 1, 2, 3, 4]


def test_assessed_scans_survive_a_round_trip_without_pickle(tmp_path):
    from ptool.evaluation.scans import load_scans, save_scans
    from ptool.errors import PtoolError
    table = random_ptools(3, np.random.default_rng(3)).assign(cloud=["a_1", "a_1", "b_1"])
    descs = {"a_1": np.arange(6.0).reshape(2, 3), "b_1": np.ones((1, 3))}
    save_scans(tmp_path / "c", table, descs, ["c_1: no segment could be fitted"])
    back, back_descs = load_scans(tmp_path / "c")
    pd.testing.assert_frame_equal(back, table)
    assert back_descs.keys() == descs.keys() and np.array_equal(back_descs["a_1"], descs["a_1"])
    assert pd.read_csv(tmp_path / "c" / "errors.csv").tool.tolist() == ["c_1"]
    with pytest.raises(PtoolError, match="candidates stage"):
        load_scans(tmp_path / "missing")


def test_physics_ceiling_rates_held_out_tools_by_the_training_folds_thresholds():
    from scripts.physics_ceiling import physics_rows
    tools = ["a_1", "a_2", "b_1", "b_2", "c_1", "c_2"]
    ptools = pd.DataFrame({"cloud": [t for t in tools for _ in range(2)],
                           "value": [0.1, np.nan, 0.2, 0.1, 1.0, 0.9, 1.1, 0.5, 2.0, 1.9, 2.2,
                                     np.nan]})
    labels = pd.DataFrame({"tool": tools, "rating": [1, 1, 2, 2, 4, 4]})
    fold_of = {t: int(t[-1]) - 1 for t in tools}             # fold 0: *_1, fold 1: *_2
    rows = physics_rows("t", ptools, labels, fold_of, folds=2, steps=100)
    assert len(rows) == 6 and set(rows.fold) == {0, 1}
    assert rows.set_index("tool").physics_value["c_2"] == pytest.approx(2.2)
    assert list(rows.physics) == list(rows.truth)           # the values separate the labels


def test_training_rows_pool_toolweb_and_augmented_ptools_and_subsample_by_seed():
    rng = np.random.default_rng(2)
    own = random_ptools(5, rng).assign(cloud="a_1", value=[1.0, np.nan, 3.0, 4.0, 5.0])
    aug = random_ptools(7, rng).assign(value=10.0, parent_a=0, parent_b=1)
    rows = training_rows(own, aug, size=100, seed=0)
    assert len(rows) == 12 and list(rows.columns) == KINDS + list(VECTOR_NAMES) + ["value"]
    assert rows.value.isna().sum() == 1            # a failed p-tool stays failed: training_values decides
    small = training_rows(own, aug, size=6, seed=0)
    assert len(small) == 6 and small.equals(training_rows(own, aug, size=6, seed=0))
    assert not small.equals(training_rows(own, aug, size=6, seed=1))


def test_a_folds_task_function_learns_unlabelled_clouds_outside_the_held_out_categories():
    rng = np.random.default_rng(3)
    own = random_ptools(4, rng).assign(cloud=["spoon_1", "spoon_2", "knife_1", "knife_2"], value=1.0)
    data = FoldData(own, own.iloc[:0], pd.DataFrame({"tool": ["spoon_1", "knife_1"], "rating": [2, 3]}))
    assert gp_tools(data, ["knife_1"]) == {"spoon_1", "spoon_2"}     # spoon_2 has no label


def test_accuracy_per_rating_counts_exact_ratings_and_unrated_tools_as_1():
    from ptool.evaluation.tables import rating_accuracy
    rows = pd.DataFrame({"truth": [1, 1, 2, 4, 4], "ours": [1, np.nan, 3, 4, 2],
                         "constant": [2, 2, 2, 2, 2]})
    table = rating_accuracy(rows, ("ours", "constant"))
    assert list(table.index) == [1, 2, 3, 4] and list(table.tools) == [2, 1, 0, 2]
    assert list(table.ours.fillna(-1)) == [1.0, 0.0, -1, 0.5]   # unrated counts as rated 1
    assert list(table.constant.fillna(-1)) == [0.0, 1.0, -1, 0.0]


def test_k_is_the_smallest_within_the_tolerance_of_the_best_mean():
    from scripts.check_trials import chosen_k
    one = pd.DataFrame({"a": [0.90, 0.93, 0.95, 0.99], "b": [0.95, 0.90, 0.90, 0.90]},
                       index=["chain", "k=1", "k=20", "k=all"])
    two = one.assign(a=[0.90, 0.95, 0.95, 0.99])
    # a: k=1 averages 0.940, k=20 0.950 (every candidate is not a choice); b: the chain
    assert chosen_k([one, two]) == {"a": 20, "b": 0}
    assert chosen_k([two]) == {"a": 1, "b": 0}                  # 0.95 ties 0.95: the smaller


FLOOR_TRIAL_TASK = "scooping_grains"     # the task of reports/validation/trials_floor_check.csv


def committed_choice(tables: list) -> dict:
    """The k per task the committed trials choose: the check trials' (``tables``), but for the
    task whose floor was trialled after them, the floor trial's at its committed floor."""
    from ptool.pipeline.params import load_params
    from scripts.check_trials import chosen_k
    from scripts.floor_trials import chosen_at
    root = Path(__file__).resolve().parent.parent
    floor = load_params("learning", root / "params.yaml").length_scale_floor[FLOOR_TRIAL_TASK]
    trial = pd.read_csv(root / "reports" / "validation" / "trials_floor_check.csv")
    return chosen_k(tables) | {FLOOR_TRIAL_TASK: chosen_at(trial, FLOOR_TRIAL_TASK, floor)}


def test_committed_check_candidates_follow_the_committed_trials():
    from ptool.pipeline.params import load_params
    root = Path(__file__).resolve().parent.parent
    tables = [pd.read_csv(root / "reports" / "validation" / f"trials_check_seed{s}.csv",
                          index_col=0) for s in (0, 1)]
    committed = dict(load_params("learning", root / "params.yaml").check_candidates)
    assert committed_choice(tables) == committed


def test_committed_trial_rows_choose_the_committed_check_candidates():
    from ptool.pipeline.params import load_params
    from scripts.check_trials import summary
    root = Path(__file__).resolve().parent.parent
    tables = [summary(pd.read_parquet(root / "reports" / "validation"
                                      / f"trials_check_rows_seed{s}.parquet")) for s in (0, 1)]
    committed = dict(load_params("learning", root / "params.yaml").check_candidates)
    assert committed_choice(tables) == committed


def test_nested_choice_rates_each_fold_by_the_k_the_other_folds_chose():
    from scripts.check_trials import nested
    # fold 0 prefers k=1, folds 1 and 2 the chain: held out, fold 0 is rated by the chain
    # (2 off there); folds 1 and 2 see a tie between the two rules and take the smaller k
    rows = pd.DataFrame([{"task": "t", "fold": f, "tool": f"x{f}", "rule": rule, "truth": 2,
                          "rating": rating, "constant": 2}
                         for f, good in ((0, "k=1"), (1, "chain"), (2, "chain"))
                         for rule, rating in (("chain", 2 if good == "chain" else 4),
                                              ("k=1", 2 if good == "k=1" else 4))])
    table = nested(rows)
    assert table.loc["nested", "t"] == pytest.approx((5 / 9 + 1 + 1) / 3, abs=1e-3)
    assert table.loc["constant", "t"] == 1.0


def test_a_scan_rates_the_tools_it_assessed_and_leaves_the_others_unrated():
    from ptool.evaluation.validation import scan_ratings

    class Scores:
        def score(self, descriptors):
            return float(descriptors.sum())

    held = pd.DataFrame({"tool": ["a", "b", "c"], "truth": [1, 3, 4], "constant": 2})
    chosen = pd.DataFrame({"value": [2.5, 0.4], "predicted": [2.0, 0.5], "std": [0.1, 0.2],
                           "check": ["", "simulation failed (timeout)"]}, index=["c", "a"])
    frame = scan_ratings(held, chosen, (1.0, 2.0, 3.0), (0.3, 0.5, 0.7), (Scores(), (1, 2, 3)),
                         {"a": np.array([2.5]), "b": np.array([0.5])})
    assert list(frame.ours.fillna(0)) == [1, 0, 3]          # b has no candidates: unrated
    assert list(frame.sim_thresholds.fillna(0)) == [2, 0, 4]
    assert list(frame.scw.fillna(0)) == [3, 1, 0]           # c has no ScW descriptors
    assert list(frame["check"].fillna("-")) == ["simulation failed (timeout)", "-", ""]
    assert "scw" not in scan_ratings(held, chosen, (1, 2, 3), (1, 2, 3), None, {})
    assert "ours" not in held                               # the input is left as it was


def test_a_fold_calibrates_on_one_kind_of_scan_and_checks_the_others_on_held_out_tools(monkeypatch):
    from types import SimpleNamespace

    import ptool.evaluation.validation as validation

    tools = ["bottle_1_3dwh", "bottle_2_3dwh", "mug_1_3dwh", "mug_2_3dwh"]
    labels = pd.DataFrame({"tool": tools, "rating": [1, 2, 3, 4]})
    fold_of = {"bottle_1_3dwh": 0, "bottle_2_3dwh": 0, "mug_1_3dwh": 1, "mug_2_3dwh": 1}
    seen, calibrated = [], []

    def chosen_values(table, gp, task, k, value_range, seed, workers, checked, trials,
                      repeated):
        seen.append((sorted(table.cloud.unique()), id(checked)))
        index = sorted(table.cloud.unique())
        return pd.DataFrame({"candidate": 0, "value": 2.5, "predicted": 2.0, "std": 0.1,
                             "check": ""}, index=index)

    def chain_calibration(values, train_labels, steps):
        calibrated.append(sorted(values.index))
        return SimpleNamespace(thresholds=(1.0, 2.0, 3.0)), None

    monkeypatch.setattr(validation, "chosen_values", chosen_values)
    monkeypatch.setattr(validation, "chain_calibration", chain_calibration)
    monkeypatch.setattr(validation, "fold_baselines",
                        lambda *a: (SimpleNamespace(thresholds=(0.5, 1.0, 1.5)), 2))
    monkeypatch.setattr(validation, "fit_fold_gp", lambda *a: (None, 7))
    monkeypatch.setattr(validation, "best_values", lambda ptools: {})
    monkeypatch.setattr(validation, "train_scw", lambda *a: (_ for _ in ()).throw(
        validation.PtoolError("no tool rated 4")))
    data = validation.FoldData(pd.DataFrame({"cloud": pd.Series([], dtype=str)}),
                               pd.DataFrame(), labels)
    web = pd.DataFrame({"cloud": tools})
    scans = {"web": validation.ScanSet(web, {}),
             "kinect": validation.ScanSet(web[web.cloud != "bottle_2_3dwh"], {}),
             "none": validation.ScanSet(web[web.cloud == "mug_1_3dwh"], {})}
    settings = {"threshold_steps": 10, "fit_size": 10, "seed": 0, "gp": {},
                "scw_ideal_tools": 1, "scw_nu": 0.2, "check_candidates": 1, "check_trials": 1,
                "workers": 1}
    rated = validation.rate_fold("scooping_grains", data, fold_of, 0, scans, scw_train={},
                                 settings=settings, calibrate_on="web")
    assert seen[0][0] == tools                                   # training tools too
    assert seen[1][0] == ["bottle_1_3dwh"]                       # held-out tools alone
    assert len(seen) == 2                                        # "none" holds no held-out tool
    assert len({checked for _, checked in seen}) == 2            # a cache per kind
    assert calibrated == [tools]
    assert list(rated["web"].ours) == [3, 3]
    assert list(rated["kinect"].ours.fillna(0)) == [3, 0]        # bottle_2 was not scanned
    assert rated["none"].ours.isna().all() and list(rated["none"].truth) == [1, 2]
    with pytest.raises(validation.PtoolError, match="calibrate_on"):
        validation.rate_fold("scooping_grains", data, fold_of, 0, scans, {}, settings, "scan")


def test_scan_calibration_trials_pool_each_training_tool_once_per_kind_of_scan():
    from scripts.scan_calibration_trials import rule_thresholds
    from ptool.learning.calibration import calibrate_thresholds

    tools = [f"t{i}" for i in range(8)]
    labels = pd.Series([1, 1, 2, 2, 3, 3, 4, 4], index=tools)
    web = pd.DataFrame({"value": np.arange(8.0)}, index=tools)
    kinect = pd.DataFrame({"value": np.arange(6.0) / 2}, index=tools[:6])   # t6, t7 unscanned
    cuts = rule_thresholds({"web": web, "kinect": kinect}, tools[:7], labels, steps=20)
    alone = calibrate_thresholds({t: [web.value[t]] for t in tools[:7]}, labels[:7].to_dict(),
                                 steps=20).thresholds
    assert tuple(cuts["web"]) == tuple(alone)                # t7 is not a training tool
    assert cuts["kinect"][0] < cuts["web"][0]                # the scans' values are halved
    pooled = calibrate_thresholds(
        [[v] for v in list(web.value[:7]) + list(kinect.value)],
        list(labels[:7]) + list(labels[:6]), steps=20).thresholds
    assert tuple(cuts["pooled"]) == tuple(pooled)           # 13 observations: 7 clean, 6 scans


def test_floor_trials_score_each_fold_and_average_over_folds():
    from scripts.floor_trials import fold_table
    # floor 3 rates both folds' tools right; floor 0.01 is one off in fold 1 (8/9); the
    # constant rating (2) is one off for the tools rated 1
    rows = pd.DataFrame([{"floor": floor, "fold_seed": 0, "rule": "k=1", "fold": fold,
                          "tool": f"x{fold}{i}", "truth": truth, "constant": 2,
                          "rating": truth + (floor < 1 and fold == 1)}
                         for floor in (0.01, 3.0) for fold in (0, 1)
                         for i, truth in enumerate((1, 2))])
    table = fold_table(rows).set_index("floor")
    assert table.loc[3.0, "fold0"] == table.loc[3.0, "fold1"] == table.loc[3.0, "mean"] == 1.0
    assert table.loc[0.01, "fold1"] == pytest.approx(8 / 9, abs=1e-4)
    assert table.loc[0.01, "mean"] == pytest.approx((1 + 8 / 9) / 2, abs=1e-4)
    assert table.loc[0.01, "constant"] == pytest.approx((8 / 9 + 1) / 2, abs=1e-4)


def test_floor_trials_choose_k_at_a_floor_from_both_splits():
    from scripts.floor_trials import chosen_at
    # at floor 3, k = 1 is best on split 0 and k = 2 on split 1; k = 2's mean over the splits
    # is the best; at floor 0.01, k = 1 is within the tolerance of k = 2 and smaller
    table = pd.DataFrame([
        {"floor": 3.0, "fold_seed": 0, "rule": "k=1", "mean": 0.94},
        {"floor": 3.0, "fold_seed": 0, "rule": "k=2", "mean": 0.935},
        {"floor": 3.0, "fold_seed": 1, "rule": "k=1", "mean": 0.91},
        {"floor": 3.0, "fold_seed": 1, "rule": "k=2", "mean": 0.93},
        {"floor": 0.01, "fold_seed": 0, "rule": "k=1", "mean": 0.92},
        {"floor": 0.01, "fold_seed": 0, "rule": "k=2", "mean": 0.921}])
    assert chosen_at(table, "scooping_grains", 3.0) == 2
    assert chosen_at(table, "scooping_grains", 0.01) == 1
    with pytest.raises(SystemExit):
        chosen_at(table, "scooping_grains", 1.0)


def test_check_trials_value_each_rule_by_the_best_run_of_the_best_ranked():
    from ptool.geometry.ptool import VECTOR_NAMES
    from scripts.check_trials import fold_values

    class Ranked:                        # ranks a candidate by its first input
        def predict(self, X):
            return X[:, 0]

    cands = pd.DataFrame(0.0, index=[10, 11, 12], columns=list(VECTOR_NAMES))
    cands[VECTOR_NAMES[0]] = [3.0, 2.0, 1.0]
    cands["cloud"] = "a"
    runs = pd.Series({10: 0.2, 11: 0.9, 12: 0.5})
    values = fold_values(Ranked(), cands, runs, "cutting_lasagna")
    assert values["chain"] == {"a": 1.0}            # the best mean, 3.0, clipped to the range
    assert values["k=1"] == {"a": 0.2} and values["k=2"] == {"a": 0.9}
    assert values["k=all"] == {"a": 0.9}


def test_chosen_trials_pick_by_trial_0_among_the_best_ranked_and_average_the_runs():
    from ptool.geometry.ptool import VECTOR_NAMES
    from scripts.chosen_trials import mean_of_runs, winners

    class Ranked:                        # ranks a candidate by its first input
        def predict(self, X):
            return X[:, 0]

    cands = pd.DataFrame(0.0, index=[10, 11, 12, 13], columns=list(VECTOR_NAMES))
    cands[VECTOR_NAMES[0]] = [3.0, 2.0, 1.0, 5.0]
    cands["cloud"] = ["a", "a", "a", "b"]
    runs = pd.Series({10: 0.2, 11: 0.9, 12: 1.0, 13: 0.1})
    # a's two best-ranked are 10 and 11; 12 runs best but is ranked third
    assert winners(Ranked(), cands, runs, 2).to_dict() == {"a": 11, "b": 13}
    assert winners(Ranked(), cands, runs, 3).to_dict() == {"a": 12, "b": 13}
    three = pd.DataFrame({"value_0": [1.0, 2.0], "value_1": [3.0, np.nan],
                          "value_2": [5.0, 4.0]}, index=[11, 13])
    assert mean_of_runs(three, 1, 0.0).tolist() == [1.0, 2.0]
    assert mean_of_runs(three, 3, -1.0).tolist() == [3.0, 5.0 / 3]   # the failed run at -1


def test_out_of_fold_thresholds_come_from_the_other_folds_values():
    from scripts.out_of_fold_trials import out_of_fold_ratings, summary
    # fold f's values sit on their own scale (a 1 at f + 0.1, a 4 at f + 0.9), so each fold's
    # own thresholds would rate it right and the other folds' rate it wrong: fold 0 by cuts at
    # 1.5, 1.5, 3.1 (both 1), fold 1 by 0.5, 0.5, 4.1 (both 3), fold 2 by 0.5, 0.5, 1.5; a tool
    # without a value keeps its rating (2)
    held = pd.DataFrame([{"task": "t", "fold": f, "tool": f"x{f}{i}", "truth": truth,
                          "value": f + value, "ours": 2}
                         for f in range(3) for i, (truth, value) in enumerate(((1, 0.1), (4, 0.9)))])
    held.loc[5, "value"] = float("nan")
    rated = out_of_fold_ratings(held, steps=50)
    assert rated.out_of_fold.tolist() == [1, 1, 3, 3, 4, 2]
    table = summary(rated)
    assert table.loc["pooled", "ours"] == pytest.approx((8 / 9 + 5 / 9) / 2, abs=1e-4)
    assert table.loc["pooled", "out_of_fold"] == pytest.approx(
        np.mean([1 / 2, (5 / 9 + 8 / 9) / 2, 5 / 18]), abs=1e-4)
    assert table.loc["pooled", "folds_at_least"] == 1 and table["folds_at_least"].dtype.kind == "i"
    scans = held.assign(value=[0.9, 0.1, 1.9, 1.1, 2.9, 2.1])  # the scans rated the other way
    assert out_of_fold_ratings(held, 50, scans).out_of_fold.tolist() != rated.out_of_fold.tolist()


def test_check_statistics_rate_by_the_second_best_and_the_best_three_checked_runs():
    from scripts.check_trials import fold_values

    class Ranked:  # ranks a tool's candidates by their first input, highest first
        def predict(self, X):
            return X[:, 0]

    cands = pd.DataFrame(np.zeros((4, len(VECTOR_NAMES))), columns=list(VECTOR_NAMES))
    cands[VECTOR_NAMES[0]] = [4.0, 3.0, 2.0, 1.0]
    cands["cloud"] = "a"
    runs = pd.Series([0.2, 0.8, 0.5, 0.9])  # the 4th-ranked candidate does best
    values = fold_values(Ranked(), cands, runs, "lifting_pancake", statistics=True)
    assert values["k=3"]["a"] == 0.8 and values["k=all"]["a"] == 0.9
    assert values["k=3 2nd"]["a"] == 0.5 and values["k=all 2nd"]["a"] == 0.8
    assert values["k=3 top3"]["a"] == pytest.approx(0.5)
    assert values["k=all top3"]["a"] == pytest.approx((0.9 + 0.8 + 0.5) / 3)
    assert "k=1 2nd" not in values and "k=2 2nd" in values
    assert set(fold_values(Ranked(), cands, runs, "lifting_pancake")) == {
        "chain", "k=1", "k=2", "k=3", "k=5", "k=10", "k=20", "k=all"}


def test_longest_part_roundness_is_its_two_shorter_semi_axes_ratio():
    from scripts.scan_cross_sections import AXES, longest_parts
    cands = pd.DataFrame([["rollingpin_1_3dwh", 0.02, 0.2, 0.01],   # the longest part: 0.5
                          ["rollingpin_1_3dwh", 0.05, 0.05, 0.05],
                          ["mug_1_3dwh", 0.3, 0.1, 0.1]], columns=["cloud", *AXES])
    table = longest_parts(cands, {"rollingpin"})
    assert table.index.tolist() == ["rollingpin_1_3dwh"]
    assert table.loc["rollingpin_1_3dwh"].tolist() == pytest.approx([0.2, 0.5])


def test_rounding_sets_the_two_shorter_semi_axes_to_the_longer_of_them():
    from scripts.scan_cross_sections import AXES, rounded
    parts = pd.DataFrame([[0.02, 0.2, 0.012], [0.1, 0.03, 0.05]], columns=AXES)
    assert rounded(parts)[AXES].to_numpy().tolist() == [[0.02, 0.2, 0.02], [0.1, 0.05, 0.05]]
    assert parts.loc[0, "action_a3_m"] == 0.012  # the input is left as it was


def test_selection_trials_reuse_a_stage_run_for_the_same_ptool_at_another_row(tmp_path):
    from ptool.learning.stage import save_checks
    from scripts.selection_trials import checks_by_key
    vectors = np.random.default_rng(0).uniform(VECTOR_LOWER, VECTOR_UPPER, (3, len(VECTOR_NAMES)))
    stage = pd.DataFrame(vectors[:2], columns=list(VECTOR_NAMES)).assign(
        grasp_kind="superquadric", action_kind="superquadric")
    save_checks({0: (1.5, ""), 1: (0.0, "timeout")}, stage, 0, tmp_path / "stage.parquet")
    other = pd.DataFrame(vectors[2:], columns=list(VECTOR_NAMES)).assign(
        grasp_kind="superquadric", action_kind="superquadric")
    new = pd.concat([stage.iloc[[1]], other], ignore_index=True)   # row 1 now holds another
    found = checks_by_key(tmp_path / "stage.parquet", new, 0)
    assert found[["row", "value", "reason"]].values.tolist() == [[0, 0.0, "timeout"]]
    assert checks_by_key(tmp_path / "stage.parquet", new, 1).empty        # another seed's runs
    assert checks_by_key(tmp_path / "missing.parquet", new, 0).empty


def test_candidate_physics_rates_held_out_tools_by_thresholds_from_the_training_clouds():
    from scripts.candidate_physics import best_runs, fold_rows, summary
    cands = pd.DataFrame({"cloud": ["a", "a", "b", "c", "c", "d"]})
    runs = pd.Series([0.1, 0.9, 0.2, 0.5, 0.3, 0.95])
    assert best_runs(cands, runs).to_dict() == {"a": 0.9, "b": 0.2, "c": 0.5, "d": 0.95}
    labels = pd.Series({"a": 4, "b": 1, "c": 1, "d": 4, "e": 1, "f": 1})
    fold_of = {"a": 0, "b": 0, "c": 0, "f": 0, "d": 1, "e": 1}
    # held-out e (rated 1) at 0.8 would move the top threshold above itself if it were learnt
    best = {"web": {"a": 0.9, "b": 0.2, "c": 0.5, "d": 0.95, "e": 0.8},
            "kinect": {"d": 0.5}}                  # e has no scan: rated 1
    rows = fold_rows("t", 1, fold_of, labels, best, steps=100)
    assert rows.set_index(["kind", "tool"]).rating.to_dict() == {
        ("web", "d"): 4, ("web", "e"): 4, ("kinect", "d"): 1, ("kinect", "e"): 1}
    assert set(rows.constant) == {2}               # best for the training labels 4, 1, 1, 1
    table = summary(pd.concat([rows, rows.assign(fold=0)]))
    # from the scans d (4) is rated 1 and e (1) 1: ((9 - 9) + 9) / 2 / 9
    assert table.loc[("t", "kinect"), ["physics_all", "constant"]].tolist() == [0.5, 0.7222]
    assert table.loc[("t", "web"), "physics_all_std"] == 0.0


def test_candidate_physics_can_rate_each_kind_by_thresholds_from_its_own_training_values():
    from scripts.candidate_physics import fold_rows
    labels = pd.Series({"a": 4, "b": 1, "c": 4, "d": 1})
    fold_of = {"a": 0, "b": 0, "c": 1, "d": 1}
    # the scans shift every value down 0.4: clean thresholds rate the scanned c (4) as 1
    best = {"web": {"a": 0.9, "b": 0.2, "c": 0.9, "d": 0.2},
            "kinect": {"a": 0.5, "b": 0.1, "c": 0.5, "d": 0.1}}
    ratings = {own: fold_rows("t", 1, fold_of, labels, best, 100, own)
               .set_index(["kind", "tool"]).rating.to_dict() for own in (False, True)}
    assert ratings[False][("kinect", "c")] < 4 and ratings[True][("kinect", "c")] == 4
    assert {k: v for k, v in ratings[True].items() if k[0] == "web"} == {
        k: v for k, v in ratings[False].items() if k[0] == "web"}
    assert ratings[True][("kinect", "d")] == 1


def test_candidate_physics_shapes_describe_each_rating_by_its_tools_best_candidates():
    from scripts.candidate_physics import best_shapes
    cands = pd.DataFrame({"cloud": ["a", "a", "b", "c"], "action_a1_m": [0.05, 0.002, 0.01, 0.03],
                          "action_a2_m": [0.02, 0.03, 0.02, 0.03],
                          "action_a3_m": [0.01, 0.04, 0.03, 0.03]})
    runs = pd.Series([0.2, 0.8, 0.4, 0.6])   # a's best is its thin candidate
    table = best_shapes(cands, runs, pd.Series({"a": 4, "b": 1, "c": 1}))
    assert table.loc[4].tolist() == [1, 0.8, 2.0, 1.0]
    assert table.loc[1].tolist() == [2, 0.5, 20.0, 0.0]


def test_candidate_training_adds_only_training_clouds_candidates_of_both_kinds_with_their_runs():
    from scripts.candidate_training_trials import added_rows
    tables = {"web": pd.DataFrame({"cloud": ["a", "b", "c"], "x": [1, 2, 3]}),
              "kinect": pd.DataFrame({"cloud": ["a", "c", "c"], "x": [4, 5, 6]})}
    runs = {"web": pd.Series([0.1, 0.2, 0.3]), "kinect": pd.Series([0.4, 0.5, 0.6])}
    every = added_rows(tables, runs, {"a", "c"}, 10, seed=0)
    assert sorted(zip(every.x, every.value)) == [(1, 0.1), (3, 0.3), (4, 0.4), (5, 0.5), (6, 0.6)]
    drawn = added_rows(tables, runs, {"a", "c"}, 2, seed=0)
    assert len(drawn) == 2 and set(drawn.cloud) <= {"a", "c"}
    assert drawn.equals(added_rows(tables, runs, {"a", "c"}, 2, seed=0))
    assert added_rows(tables, runs, {"a"}, 0, seed=0).empty


def test_other_splits_summary_scores_ours_and_the_constant_per_task_and_pooled_per_fold():
    from scripts.other_splits import summary
    rows = pd.DataFrame({"kind": "web", "task": ["a", "a", "a", "b", "b"],
                         "fold": [0, 1, 1, 0, 1], "truth": [1, 4, 4, 1, 1],
                         "ours": [1, 1, 4, None, 4], "constant": 2})
    table = summary(rows)
    # a: folds 1 and 0.5 (not 2/3 over all its tools); b's unassessed tool is rated 1, right
    assert table.loc[("web", "a"), "ours"] == 0.75 and table.loc[("web", "b"), "ours"] == 0.5
    # pooled per fold: 1 and 1/3 (not 3/5 over all tools)
    assert table.loc[("web", "pooled"), "ours"] == round((1 + 1 / 3) / 2, 4)
    assert table.loc[("web", "a"), "constant"] == round((8 / 9 + 5 / 9) / 2, 4)


def test_candidate_training_values_each_tool_by_the_best_run_of_its_k_best_ranked_candidates():
    from ptool.geometry.ptool import VECTOR_NAMES
    from scripts.candidate_training_trials import checked_values

    class Ranked:                     # the task function's means: the table's column m
        def predict(self, X):
            return X[:, 0]
    table = pd.DataFrame(0.0, index=range(4), columns=list(VECTOR_NAMES))
    table[VECTOR_NAMES[0]] = [0.9, 0.8, 0.1, 0.5]
    table["cloud"] = ["a", "a", "a", "b"]
    runs = pd.Series([0.2, 0.6, 0.99, 0.3])          # a's best run is its worst-ranked
    assert checked_values(Ranked(), table, runs, 2) == {"a": 0.6, "b": 0.3}
    assert checked_values(Ranked(), table, runs, 3) == {"a": 0.99, "b": 0.3}


def test_conditioned_task_function_keeps_its_hyperparameters_and_learns_every_row():
    from ptool.learning.gp import TaskFunction
    from scripts.task_function_trials import condition
    rng = np.random.default_rng(0)
    X = rng.random((60, 2))
    y = np.sin(6 * X[:, 0]) + X[:, 1]
    gp = TaskFunction(random_state=0, max_iter=50).fit(X[:20], y[:20])
    theta, before = gp.theta_.copy(), gp.predict(X[20:])
    same = condition(TaskFunction(random_state=0, max_iter=50).fit(X[:20], y[:20]), X[:20], y[:20])
    assert np.allclose(same.predict(X[20:]), before)
    condition(gp, X, y)
    refitted = TaskFunction(random_state=0, max_iter=50).fit(X, y)
    assert len(gp.y_train_) == 60 and not np.allclose(refitted.theta_, theta)
    assert np.array_equal(gp.theta_, theta)                    # kept, not fitted again
    assert np.abs(gp.predict(X[20:]) - y[20:]).mean() < np.abs(before - y[20:]).mean()


def test_floor_trials_replace_only_the_named_tasks_floors_and_refuse_unknown_tasks():
    import dataclasses
    from ptool.errors import PtoolError
    from scripts.task_function_trials import with_floors
    Learning = dataclasses.make_dataclass("Learning", ["length_scale_floor"], frozen=True)
    Inputs = dataclasses.make_dataclass("Inputs", ["learning"], frozen=True)
    inputs = Inputs(Learning({"a": 3.0, "b": 0.01}))
    assert with_floors(inputs, ["b=3", "a=10"]).learning.length_scale_floor == {"a": 10.0, "b": 3.0}
    assert inputs.learning.length_scale_floor == {"a": 3.0, "b": 0.01}
    for bad in (["c=3"], ["a"], ["a="], ["a=x"], ["a=nan"], ["a=inf"], ["a=-1"], ["a=0"]):
        with pytest.raises(PtoolError):
            with_floors(inputs, bad)


def test_two_part_task_function_expects_a_failure_at_the_floor_and_learns_values_apart():
    from ptool.errors import PtoolError
    from scripts.task_function_trials import TwoPartFunction, two_part_fit

    class Column:                     # a part whose prediction is one input column
        def __init__(self, j):
            self.j = j

        def predict(self, X, return_std=False):
            return (X[:, self.j], X[:, 2]) if return_std else X[:, self.j]
    X = np.array([[1.5, 4.0, 0.1], [0.5, 4.0, 0.2], [-0.2, 4.0, 0.3]])
    two = TwoPartFunction(Column(0), Column(1))
    assert np.allclose(two.predict(X), [4.0, 2.0, 0.0])        # p clipped to [0, 1]
    assert np.allclose(two.predict(X, return_std=True)[1], [0.1, 0.2, 0.3])
    rng = np.random.default_rng(0)
    ptools = random_ptools(40, rng).assign(cloud=[f"a_{i % 4}" for i in range(40)])
    ptools["value"] = np.where(np.arange(40) % 3 == 0, np.nan, 5.0 + rng.random(40))
    augmented = ptools.iloc[:0].assign(cloud_a=[], cloud_b=[])
    data = FoldData(ptools, augmented, pd.DataFrame(columns=["tool", "rating"]))
    train = {"a_0", "a_1", "a_2", "a_3"}
    gp, n = two_part_fit(data, train, 30, 0, {"max_iter": 30})
    committed, _ = fit_fold_gp(data, train, 30, 0, {"max_iter": 30})
    assert n == 30 and np.allclose(gp.succeeds.X_train_, committed.X_train_)   # the same rows
    ran = training_rows(ptools, augmented, 30, 0).value.notna().to_numpy()
    assert len(gp.value.y_train_) == ran.sum() < 30                # the values of those that ran
    assert gp.succeeds.y_mean_ == ran.mean()                       # 1 if it ran, else 0
    with pytest.raises(PtoolError):
        two_part_fit(data, train, 30, 0, {"max_iter": 30}, extra=ptools)


def test_category_losses_split_each_tasks_metric1_shortfall_by_category():
    from ptool.learning.calibration import metric1
    from scripts.loss_by_category import category_losses
    rows = pd.DataFrame({"task": ["a"] * 4 + ["b"] * 2, "category": ["y", "y", "x", "x", "x", "z"],
                         "truth": [4, 1, 2, 3, 1, 2], "ours": [1, 1, None, 3, 2, 2],
                         "constant": 2, "physics": [4, 2, 2, 3, 1, 1]})
    table = category_losses(rows)
    assert table.loc[("a", "y"), "loss_ours"] == round(9 / 9 / 4, 4)     # 4 rated 1
    assert table.loc[("a", "x"), "loss_ours"] == round(1 / 9 / 4, 4)     # unrated counts as 1
    a = table.loc["a"]
    assert abs(a.loss_ours.sum() - (1 - metric1([1, 1, 1, 3], [4, 1, 2, 3]))) < 1e-4
    assert list(a.index) == ["y", "x"] and a.tools.tolist() == [2, 2]   # largest loss first
    assert table.loc[("b", "z"), "loss_physics"] == round(1 / 9 / 2, 4)


def test_ordinal_ratings_are_the_least_expected_squared_error_or_the_best_constant():
    from ptool.learning.calibration import ratings_from_thresholds
    from scripts.ordinal_trials import expected_rating, fit_ordinal, ordinal_thresholds
    rng = np.random.default_rng(0)
    truth = rng.integers(1, 5, 400)
    values = truth + rng.normal(0, 0.5, 400)
    thresholds = ordinal_thresholds(values, truth)
    assert np.all(np.abs(np.array(thresholds) - [1.5, 2.5, 3.5]) < 0.3)
    z = (values - values.mean()) / values.std()
    rated = ratings_from_thresholds(values, thresholds)
    assert np.mean(rated == np.rint(expected_rating(fit_ordinal(z, truth), z))) > 0.99
    flat = ordinal_thresholds(rng.random(60), np.r_[np.full(40, 2), np.full(20, 3)])
    assert set(ratings_from_thresholds(rng.random(100) * 10 - 5, flat)) == {2}   # the constant


def test_ordinal_ratings_fall_back_to_the_constant_and_leave_unreached_ratings_out(monkeypatch):
    import scripts.ordinal_trials as ordinal
    values, truth = np.linspace(0, 1, 9), np.array([1, 1, 1, 1, 2, 2, 2, 1, 1])
    def model(beta, theta1, gap2, gap3):
        monkeypatch.setattr(ordinal, "fit_ordinal", lambda z, r: np.array([beta, theta1, gap2, gap3]))
        return ordinal.ordinal_thresholds(values, truth)
    B = ordinal.BEYOND
    assert model(-1.0, 0.0, 0.0, 0.0) == (B, B, B)     # no positive slope: the constant, 1
    assert model(5.0, -50.0, 0.0, 0.0) == (B, B, B)    # rates every tool 4, worse than constant 1
    a, b, c = model(2.0, 0.0, np.log(3.0), np.log(300.0))   # E[r] never reaches 3.5
    assert -B < a < b < B and c == B


def test_bagged_thresholds_rate_the_rounded_mean_of_the_resamples_ratings():
    from ptool.learning.calibration import calibrate_thresholds, ratings_from_thresholds
    from scripts.bagged_trials import bagged_thresholds
    rng = np.random.default_rng(1)
    truth = rng.integers(1, 5, 40)
    values = truth + rng.normal(0, 0.8, 40)
    thresholds = bagged_thresholds(values, truth, steps=100, bootstraps=30, seed=3)
    draw = np.random.default_rng(3)
    each = []
    for _ in range(30):        # the same resamples, rated one by one
        pick = draw.integers(0, 40, 40)
        each.append(calibrate_thresholds([[v] for v in values[pick]], truth[pick]).thresholds)
    probe = np.r_[np.linspace(-2, 7, 500), np.ravel(each)]   # every resample's step too
    mean = np.mean([ratings_from_thresholds(probe, t) for t in each], axis=0)
    assert np.array_equal(ratings_from_thresholds(probe, thresholds), np.floor(mean + 0.5))
    assert len(set(ratings_from_thresholds(probe, thresholds))) == 4


def test_bagged_thresholds_pick_the_right_order_statistic_of_distinct_thresholds(monkeypatch):
    import types
    import scripts.bagged_trials as bagged
    from ptool.learning.calibration import ratings_from_thresholds
    draw, each = np.random.default_rng(5), []
    def search(values, ratings, steps):      # distinct triples: no tie hides a wrong index
        each.append(tuple(np.sort(draw.uniform(0, 10, 3))))
        return types.SimpleNamespace(thresholds=each[-1])
    monkeypatch.setattr(bagged, "calibrate_thresholds", search)
    thresholds = bagged.bagged_thresholds(np.arange(8.0), np.r_[1, 1, 2, 2, 3, 3, 4, 4], 100,
                                          bootstraps=31)
    probe = np.r_[np.linspace(-1, 11, 400), np.ravel(each)]
    mean = np.mean([ratings_from_thresholds(probe, t) for t in each], axis=0)
    assert np.array_equal(ratings_from_thresholds(probe, thresholds), np.floor(mean + 0.5))


def test_trial_calibrations_see_the_labelled_tools_values_in_the_order_of_their_ratings():
    from scripts.trial_inputs import calibration_with
    values = pd.Series({"c": 3.0, "a": 1.0, "x": 9.0, "b": 2.0})      # x has no label
    labels = pd.DataFrame({"tool": ["b", "c", "a", "y"], "rating": [2, 4, 1, 3]})
    seen = []
    calibration = calibration_with(lambda v, r, steps: seen.append((list(v), list(r))) or (0, 1, 2))
    result, truth = calibration(values, labels)
    assert seen == [([1.0, 2.0, 3.0], [1, 2, 4])] and list(truth) == [1, 2, 4]
    assert result.thresholds == (0, 1, 2)


def test_kind_accuracy_is_each_true_ratings_share_rated_exactly_per_kind():
    from scripts.recall_trials import kind_accuracy
    rows = pd.DataFrame({"kind": ["web"] * 5 + ["kinect"] * 2,
                         "truth": [1, 1, 3, 4, 4, 1, 2],
                         "ours": [1, 2, 3, np.nan, 4, np.nan, 1]})   # NaN: unassessed, as 1
    table = kind_accuracy(rows)
    assert table.loc["web"].tolist()[0] == 0.5 and table.loc["web", 3] == 1.0
    assert table.loc["web", 4] == 0.5 and np.isnan(table.loc["web", 2])
    assert table.loc["kinect", 1] == 1.0 and table.loc["kinect", 2] == 0.0


def test_separation_is_the_chance_a_higher_rated_tool_has_the_higher_value():
    from scripts.rating_separation import separation
    assert separation(np.array([3.0, 4.0]), np.array([1.0, 2.0])) == 1.0
    assert separation(np.array([1.0, 2.0]), np.array([3.0, 4.0])) == 0.0
    # of the four pairs: 2 > 1, 2 = 2 (a half), 3 > 1, 3 > 2
    assert separation(np.array([2.0, 3.0]), np.array([1.0, 2.0])) == 3.5 / 4
    assert np.isnan(separation(np.array([]), np.array([1.0])))


def test_task_separation_leaves_unvalued_tools_out_of_the_areas():
    from scripts.rating_separation import task_separation
    rows = pd.DataFrame({"truth": [1, 2, 2, 3, 4, 4], "ours": [1, 2, 2, 2, 4, np.nan],
                         "value": [0.0, 1.0, 2.0, 3.0, np.nan, 0.5],
                         "physics_value": [0.0, 1.0, 1.0, 2.0, 2.0, 2.0]})
    out = task_separation(rows)
    assert out["tools_3-4_vs_2"] == "3/2"                  # every rated tool counted
    # the 4 without a value is left out: 3 above both 2s, 0.5 below both
    assert out["value_3-4_vs_2"] == 0.5 and out["physics_value_3-4_vs_2"] == 1.0
    assert out["value_4_vs_3"] == 0.0 and out["physics_value_4_vs_3"] == 0.5
    assert out["accuracy_3"] == 0.0 and out["accuracy_4"] == 0.5


def test_a_diverse_check_swaps_the_last_checked_for_the_best_ranked_other_kind():
    from ptool.assessment.choice import kind_diverse
    from ptool.errors import PtoolError
    closed, open_ = "superquadric", "superparaboloid"
    ranked = pd.DataFrame({"cloud": list("aaaaabbbcc"), "order": np.arange(-10.0, 0.0),
                           "action_kind": [closed] * 3 + [open_] * 2
                           + [closed, open_, closed] + [open_] * 2})
    # a: both closed, its best open part (row 3, not 4) replaces its second (row 1);
    # b: both kinds already; c: no other kind to try
    assert kind_diverse(ranked, 2).index.tolist() == [0, 3, 5, 6, 8, 9]
    # k = 3: a's third, not its second, gives way; b's three hold both kinds
    assert kind_diverse(ranked, 3).index.tolist() == [0, 1, 3, 5, 6, 7, 8, 9]
    assert kind_diverse(ranked, 1).index.tolist() == [0, 5, 8]   # one check: kept
    every_closed = ranked.assign(action_kind=closed)             # no other kind anywhere
    assert kind_diverse(every_closed, 2).index.tolist() == [0, 1, 5, 6, 8, 9]
    with pytest.raises(PtoolError, match="action kind"):
        kind_diverse(ranked.assign(action_kind=None), 3)


def test_a_diverse_chain_checks_the_best_ranked_open_part_of_an_all_closed_top(monkeypatch):
    from ptool.assessment import choice
    rng = np.random.default_rng(4)
    gp = linear_task_function(rng)
    scans = random_ptools(8, rng).assign(cloud=["a_1"] * 4 + ["b_1"] * 4)
    mean = gp.predict(scans[list(VECTOR_NAMES)].to_numpy())
    order = {tool: [i for i in np.argsort(-mean, kind="stable") if scans.cloud[i] == tool]
             for tool in ("a_1", "b_1")}
    # a_1: its two best closed, its 3rd and 4th open; b_1: its best open, the rest closed
    kinds = pd.Series("superquadric", index=scans.index)
    kinds[order["a_1"][2:]] = "superparaboloid"
    kinds[order["b_1"][0]] = "superparaboloid"
    calls = []

    def check_many(table, task, floor, seed, pool, trials=1):
        calls.append(sorted(table.index))
        return pd.DataFrame({"value": 1.0, "reason": ""}, index=table.index)

    monkeypatch.setattr(choice, "check_many", check_many)
    choice.chosen_values(scans.assign(action_kind=kinds), gp, "scooping_grains", 2,
                         (0.0, 64.0), diverse=True)
    assert calls == [sorted([order["a_1"][0], order["a_1"][2], *order["b_1"][:2]])]
