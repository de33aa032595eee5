"""Whether the chain's and the physics' values order the rare high ratings (ToolWeb only, never
a test set; it reads the validate stage's ratings and chooses nothing).

Table III's goal is every rating's accuracy above 0.25, and on the folds the chain rates few
held-out tools 3 or 4 correctly. Thresholds rate them right without rating as many lower-rated
tools as high only where their values lie above those tools'. So per kind of cloud and task
this writes the separation (the area under the ROC curve: the chance that a random tool of the
higher group has the higher value, ties a half; 0.5 is none) of the chain's value (``value``)
and of the physics alone (``physics_value``, each tool's best simulated value over its own
ToolWeb p-tools) for each pair of groups in `GROUPS`, with a seeded bootstrap 95 % interval
(each group's tools redrawn), each group's number of tools (those without a value
included), and the chain's accuracy for ratings 3 and 4:

    python -m scripts.rating_separation --ratings reports/validation/ratings.csv \\
        reports/validation/ratings_kinect.csv --kinds web kinect \\
        --out reports/validation/rating_separation.csv
"""
import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.evaluation.tables import rating_accuracy

VALUES = ("value", "physics_value")
GROUPS = {"3-4_vs_2": ((3, 4), (2,)), "4_vs_3": ((4,), (3,)), "2-4_vs_1": ((2, 3, 4), (1,))}
DRAWS = 1000
SEED = 0


def separation(high: np.ndarray, low: np.ndarray) -> float:
    """Area under the ROC curve of (n,) ``high`` against (m,) ``low`` finite values (ties a
    half); NaN when either is empty."""
    if not len(high) or not len(low):
        return float("nan")
    above = high[:, None] - low[None, :]
    return float(np.mean((above > 0) + 0.5 * (above == 0)))


def separation_interval(high: np.ndarray, low: np.ndarray, draws: int = DRAWS,
                        seed: int = SEED) -> tuple[float, float]:
    """The 2.5 and 97.5 percentiles of `separation` over ``draws`` seeded redraws (with
    replacement) of each group; NaN when either is empty."""
    if not len(high) or not len(low):
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    aucs = [separation(rng.choice(high, len(high)), rng.choice(low, len(low)))
            for _ in range(draws)]
    return tuple(float(x) for x in np.percentile(aucs, [2.5, 97.5]))


def task_separation(rows: pd.DataFrame) -> pd.Series:
    """One task's `separation` and `separation_interval` of each of `VALUES` for each of
    `GROUPS`, the groups' sizes, and the chain's accuracy for true ratings 3 and 4; ``rows``
    are the validate stage's ratings (``truth``, ``ours`` and `VALUES`), a NaN value left out."""
    out = {}
    valued = {value: rows[np.isfinite(rows[value])] for value in VALUES}
    for name, (high, low) in GROUPS.items():
        out[f"tools_{name}"] = f"{rows.truth.isin(high).sum()}/{rows.truth.isin(low).sum()}"
        for value, finite in valued.items():
            groups = [finite[value][finite.truth.isin(g)].to_numpy(float) for g in (high, low)]
            low_end, high_end = separation_interval(*groups)
            out[f"{value}_{name}"] = separation(*groups)
            out[f"{value}_{name}_95"] = f"{low_end:.2f}-{high_end:.2f}"
    accuracy = rating_accuracy(rows, ["ours"]).ours
    return pd.Series({**out, "accuracy_3": accuracy[3], "accuracy_4": accuracy[4]})


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ratings", type=Path, nargs="+", required=True,
                        help="the validate stage's ratings tables, one per kind")
    parser.add_argument("--kinds", nargs="+", required=True, help="each table's kind of cloud")
    parser.add_argument("--out", type=Path, required=True, help="the table (csv)")
    args = parser.parse_args()
    if len(args.kinds) != len(args.ratings):
        parser.error("give one kind per ratings table")
    tables = [pd.read_csv(path).groupby("task").apply(task_separation).assign(kind=kind)
              for path, kind in zip(args.ratings, args.kinds)]
    table = pd.concat(tables).reset_index().set_index(["kind", "task"]).round(3)
    table.to_csv(args.out)
    print(table.T.to_string())


if __name__ == "__main__":
    main()
