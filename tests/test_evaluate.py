"""Tables I-III from synthetic predictions: the metric, baselines and layout are right."""
import numpy as np
import pandas as pd
import pytest

from ptool.evaluation.tables import (PAPER_TABLE1, beside_paper, confusion, table1, table2, table3,
                            with_constant)


def predictions():
    rng = np.random.default_rng(0)
    rows = []
    for dataset in ("toolartec", "toolkinect"):
        for task in ("hammering_nail", "lifting_pancake", "rolling_dough", "cutting_lasagna",
                     "scooping_grains"):
            truth = rng.integers(1, 5, size=12)
            rows.append(pd.DataFrame({"dataset": dataset, "tool": [f"t{i}" for i in range(12)],
                                      "task": task, "truth": truth, "ours": truth,
                                      "scw": np.clip(truth + 1, 1, 4)}))
    return with_constant(pd.concat(rows, ignore_index=True),
                         {t: 2 for t in ("hammering_nail", "lifting_pancake", "rolling_dough",
                                         "cutting_lasagna", "scooping_grains")})


def test_table1_perfect_ours_and_shifted_scw():
    t1 = table1(predictions(), draws=2000)
    assert t1.loc[("toolartec", "paper four"), "ours"] == pytest.approx(1.0)
    assert t1.loc[("toolartec", "paper four"), "tools"] == 48
    assert t1.loc[("toolartec", "all five"), "tools"] == 60
    p = predictions()
    shifted = p[(p.dataset == "toolartec") & (p.task != "scooping_grains")]
    expected = np.mean((9 - (shifted.scw - shifted.truth) ** 2) / 9)
    assert t1.loc[("toolartec", "paper four"), "scw"] == pytest.approx(expected)
    assert 0.6 < t1.loc[("toolartec", "paper four"), "random"] < 0.8


def test_table2_has_every_task_and_table3_accuracies():
    t2 = table2(predictions(), draws=2000)
    assert len(t2) == 5 and (t2.ours == 1.0).all()
    t3 = table3(predictions())
    assert (t3.ours == 1.0).all()
    assert t3.loc[4, "scw"] == 1.0 and t3.loc[1, "scw"] == 0.0
    assert t3.loc[2, "constant"] == 1.0 and t3.loc[3, "constant"] == 0.0


def test_beside_paper_and_confusion():
    t1 = beside_paper(table1(predictions(), draws=500), PAPER_TABLE1)
    assert t1.loc[("toolartec", "paper four"), "paper_ours"] == 0.89
    c = confusion(predictions(), "scw")
    assert c.shape == (4, 4) and c.values.sum() == 120
    assert c.loc[1, 1] == 0
