"""Trial: the chain's thresholds calibrated on out-of-fold values (ToolWeb only, never a test set).

The validate stage calibrates each fold's chain thresholds on the training tools' chosen values,
which that fold's task function chose having learnt those tools' own p-tools; a held-out tool's
value is chosen by a task function that never saw its category. This trial calibrates them
instead on the training tools' values as held-out tools: each tool's chosen value from the fold
that held it out (`reports/validation/ratings.csv`, and `ratings_kinect.csv` for the scans, rated
through the same thresholds), so it simulates and fits nothing. It leaks: those folds' task
functions learnt the held-out fold's p-tools' simulated values (not its labels), so it favours
the trial. Metric 1 per task, mean over folds, and pooled (each fold's tasks together), as the
validate stage reports them, for the committed rule (``ours``) and the trial (``out_of_fold``).

    python -m scripts.out_of_fold_trials --out reports/validation/trials_out_of_fold.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from ptool.learning.calibration import metric1, ratings_from_thresholds
from ptool.learning.stage import chain_calibration
from ptool.pipeline.params import load_params

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("ours", "out_of_fold")


def out_of_fold_ratings(held: pd.DataFrame, steps: int, scans: pd.DataFrame | None = None
                        ) -> pd.DataFrame:
    """``held`` (the validate stage's ratings: task, fold, tool, truth, value, ours) with
    ``out_of_fold``: each fold's tools rated by thresholds calibrated on the other folds' tools'
    ``value`` against ``truth`` (``scans``: the same tools' ratings from another kind of scan,
    rated through those thresholds instead). A tool without a value keeps its ``ours``."""
    rated = (held if scans is None else scans).copy()
    rated["out_of_fold"] = rated["ours"].astype(float)
    for (task, fold), _ in held.groupby(["task", "fold"]):
        train = held[(held.task == task) & (held.fold != fold) & held.value.notna()]
        cal, _ = chain_calibration(train.set_index("tool")["value"],
                                   train[["tool"]].assign(rating=train.truth.to_numpy()), steps)
        these = (rated.task == task) & (rated.fold == fold) & rated.value.notna()
        rated.loc[these, "out_of_fold"] = ratings_from_thresholds(rated.loc[these, "value"],
                                                                  cal.thresholds)
    return rated


def summary(rated: pd.DataFrame) -> pd.DataFrame:
    """Metric 1 of `METHODS` per task (mean over folds) and pooled (mean over folds of each
    fold's tasks together); a column of how many folds the trial is at least the rule in."""
    def per_fold(frame):
        return frame.groupby("fold").apply(
            lambda g: pd.Series({m: metric1(g[m].astype(int), g.truth) for m in METHODS}))

    rows = {task: per_fold(g) for task, g in rated.groupby("task")} | {"pooled": per_fold(rated)}
    table = pd.DataFrame({name: f.mean().round(4) for name, f in rows.items()}).T
    table["folds_at_least"] = [int((f.out_of_fold >= f.ours - 1e-12).sum()) for f in rows.values()]
    return table


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--validation-dir", type=Path, default=ROOT / "reports" / "validation")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    steps = load_params("learning", ROOT / "params.yaml").threshold_steps
    held = pd.read_csv(args.validation_dir / "ratings.csv")
    scans = pd.read_csv(args.validation_dir / "ratings_kinect.csv")
    table = pd.concat({"clean": summary(out_of_fold_ratings(held, steps)),
                       "kinect": summary(out_of_fold_ratings(held, steps, scans))})
    table.to_csv(args.out)
    print(table.to_string())


if __name__ == "__main__":
    main()
