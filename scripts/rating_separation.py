"""Whether the chain's and the physics' values tell the rare high ratings apart (ToolWeb only,
never a test set; it reads the validate stage's ratings and chooses nothing).

Table III's goal is every rating's accuracy above 0.25, and on the folds the chain rates few
held-out tools 3 or 4 correctly. No thresholds can where the values do not order those tools
above the ones rated 2. So per kind of cloud and task this writes the separation (the area
under the ROC curve: the chance that a random tool of the higher group has the higher value,
ties counting a half; 0.5 is none) of the chain's value (``value``) and of the physics alone
(``physics_value``, each tool's best simulated value over its own ToolWeb p-tools) between
tools rated 3-4 and 2, and between 2-4 and 1, with the chain's accuracy for ratings 3 and 4:

    python -m scripts.rating_separation --ratings reports/validation/ratings.csv \\
        reports/validation/ratings_kinect.csv --kinds web kinect \\
        --out reports/validation/rating_separation.csv
"""
import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import rankdata

VALUES = ("value", "physics_value")
GROUPS = {"3-4_vs_2": ((3, 4), (2,)), "2-4_vs_1": ((2, 3, 4), (1,))}


def separation(high: np.ndarray, low: np.ndarray) -> float:
    """Area under the ROC curve of (n,) ``high`` against (m,) ``low`` values (ties a half;
    NaN entries left out); NaN when either group is empty."""
    high, low = high[np.isfinite(high)], low[np.isfinite(low)]
    if not len(high) or not len(low):
        return float("nan")
    ranks = rankdata(np.r_[high, low])[:len(high)]
    return float((ranks.sum() - len(high) * (len(high) + 1) / 2) / (len(high) * len(low)))


def task_separation(rows: pd.DataFrame) -> pd.Series:
    """One task's `separation` of each of `VALUES` for each of `GROUPS`, and the chain's
    (``ours``) accuracy for true ratings 3 and 4 (an unrated tool as 1)."""
    out = {}
    for value in VALUES:
        for name, (high, low) in GROUPS.items():
            out[f"{value}_{name}"] = separation(rows[value][rows.truth.isin(high)].to_numpy(float),
                                                rows[value][rows.truth.isin(low)].to_numpy(float))
    for rating in (3, 4):
        rated = rows[rows.truth == rating]
        out[f"accuracy_{rating}"] = float((rated.ours.fillna(1) == rating).mean())
        out[f"tools_{rating}"] = len(rated)
    return pd.Series(out)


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
    table = table.astype({f"tools_{rating}": int for rating in (3, 4)})
    table.to_csv(args.out)
    print(table.to_string())


if __name__ == "__main__":
    main()
