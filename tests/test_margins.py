"""Bootstrap intervals of cross-validated margins: the margin itself, whole categories per draw."""
import numpy as np
import pandas as pd

from ptool.evaluation.margins import margin_intervals, tool_scores
from ptool.evaluation.validation import fold_metrics, summary
from ptool.learning.calibration import metric1

FOLDS = (("bottle", "mug"), ("knife", "fork"), ("spoon", "pen", "bowl"))


def rated(seed=0, folds=FOLDS):
    """Two tasks, whole categories per fold; ours is right on knives and bowls."""
    rng = np.random.default_rng(seed)
    rows = []
    for task in ("hammering_nail", "rolling_dough"):
        for fold, cats in enumerate(folds):
            for cat in cats:
                for i in range(int(rng.integers(2, 5))):
                    truth = int(rng.integers(1, 5))
                    rows.append({"task": task, "fold": fold, "tool": f"{cat}_{i}",
                                 "category": cat, "truth": truth,
                                 "ours": truth if cat in ("knife", "bowl") else int(rng.integers(1, 5)),
                                 "constant": 2, "scw": np.nan if i == 0 else 3})
    return pd.DataFrame(rows)


def test_each_tools_score_averages_to_metric1():
    pred, truth = np.array([1, 4, 2, 3]), np.array([4, 4, 1, 3])
    assert np.isclose(tool_scores(pred, truth).mean(), metric1(pred, truth))
    assert tool_scores([1], [4])[0] == 0 and tool_scores([3], [3])[0] == 1


def test_margins_are_the_fold_means_the_summary_reports():
    rows = rated()
    table = summary(fold_metrics(rows, draws=10, seed=0))
    margins = margin_intervals(rows, draws=500, seed=0).set_index(["task", "baseline"])
    for task in ("hammering_nail", "rolling_dough", "pooled"):
        for base in ("constant", "scw"):           # an unrated tool (scw NaN) counts as 1
            assert np.isclose(margins.loc[(task, base), "margin"],
                              table.loc[task, "ours"] - table.loc[task, base])
            low, high = margins.loc[(task, base), ["low", "high"]]
            assert low <= margins.loc[(task, base), "margin"] <= high and low < high
    assert margin_intervals(rows.drop(columns="scw")).baseline.unique().tolist() == ["constant"]


def two_categories(sign):
    """One fold of categories a and b, 20 tools each, truth 2 in every task of ``sign`` (task
    -> +1 or -1): on a, ours is right and the constant off by one (+1), or the reverse (-1);
    on b both are right."""
    rows = []
    for task, s in sign.items():
        for cat in ("a", "b"):
            for i in range(20):
                off = (3, 2) if cat == "a" and s < 0 else (2, 3) if cat == "a" else (2, 2)
                rows.append({"task": task, "fold": 0, "tool": f"{cat}_{i}", "category": cat,
                             "truth": 2, "ours": off[0], "constant": off[1]})
    return pd.DataFrame(rows)


def test_a_draw_takes_whole_categories_widened_for_few_of_them():
    row = margin_intervals(two_categories({"hammering_nail": 1}), baselines=("constant",),
                           draws=4000, seed=1).iloc[0]
    gain = tool_scores(2, 2) - tool_scores(3, 2)                 # a's, per tool: 1/9
    assert np.isclose(row.margin, gain / 2)
    # a twice or b twice is drawn a quarter of the time each, and two categories' spread is
    # widened by sqrt 2: the interval passes both ends; tools drawn one by one would stay
    # within about 0.02 of the margin
    assert row.low < 0 and row.high > gain and 0 < row.below_zero < 0.5


def test_the_pooled_figure_draws_a_category_with_its_tools_in_every_task():
    # a's gain in one task is its loss in the other: drawn together, every draw is 0
    rows = two_categories({"hammering_nail": 1, "rolling_dough": -1})
    pooled = margin_intervals(rows, baselines=("constant",), draws=500, seed=0)
    pooled = pooled.set_index("task").loc["pooled"]
    assert pooled.margin == pooled.low == pooled.high == 0


def test_a_fold_of_one_category_gives_no_interval_and_draws_are_seeded():
    single = margin_intervals(rated(folds=(("bottle", "mug"), ("knife",))), draws=100)
    assert single[["low", "high", "below_zero"]].isna().all().all()
    assert np.isfinite(single.margin).all()
    again = margin_intervals(rated(), draws=300, seed=3)
    assert again.equals(margin_intervals(rated(), draws=300, seed=3))
    assert not again.equals(margin_intervals(rated(), draws=300, seed=4))
