"""Physics over every automatic candidate, rated in the validate stage's folds (ToolWeb only).

Every candidate of the candidates stage (clean clouds, ``web``) and of the kinect_candidates
stage (simulated Kinect scans, ``kinect``) is simulated once (trial 0, as a check runs it; kept
in ``--sim-dir``, resumable; `scripts.check_trials.candidate_runs`), and a tool's value is its
best run: the chain with every candidate checked (check_trials' ``k=all``), which needs no task
function. In each fold the thresholds are calibrated on the training tools' clean-cloud values
and rate the held-out tools from each kind, as the validate stage does; beside them the training
folds' constant rating (with ``--own-kind``, each kind is rated by thresholds calibrated on
the training tools' values of that kind). Metric 1 per fold, then the mean and spread (std,
ddof 0) over folds, as the stage reports them per task. ``--shapes F.csv`` also writes, per
task, kind and true rating, the tools' best candidates' values and how thin their action parts
are (`best_shapes`). Run in a worktree with a world's patch applied
(`docs/trials/patched.sh`) to rate that world, with a ``--sim-dir`` of its own: runs made by
another world's code stop the script (the simulation's fingerprint) instead of being replaced.

    python -m scripts.candidate_physics --tasks cutting_lasagna --sim-dir /tmp/runs --out F.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from ptool.evaluation.rating import constant_ratings
from ptool.learning.calibration import calibrate_thresholds, metric1
from scripts.check_trials import candidate_runs, held_out_ratings
from scripts.trial_inputs import fold_inputs
ACTION_AXES = ("action_a1_m", "action_a2_m", "action_a3_m")
THIN_M = 4e-3            # a half-extent thinner than this is blade-like


def best_runs(cands: pd.DataFrame, runs: pd.Series) -> pd.Series:
    """Each tool's best run over its candidates (index: tool)."""
    return runs.groupby(cands.cloud).max()


def best_shapes(cands: pd.DataFrame, runs: pd.Series, labels: pd.Series) -> pd.DataFrame:
    """Per true rating (``labels``: tool -> rating): the tools' median best run, their best
    candidate's thinnest action half-extent (median, mm) and the share of tools where it is
    under `THIN_M`."""
    best = cands.loc[runs.groupby(cands.cloud).idxmax()]
    best = best.assign(value=runs[best.index], rating=best.cloud.map(labels).to_numpy(),
                       thinnest_mm=1e3 * best[list(ACTION_AXES)].min(axis=1))
    grouped = best.dropna(subset=["rating"]).groupby("rating")
    return pd.DataFrame({"tools": grouped.size(), "best_value": grouped.value.median(),
                         "thinnest_mm": grouped.thinnest_mm.median(),
                         "thin_share": grouped.thinnest_mm.apply(
                             lambda mm: (mm < 1e3 * THIN_M).mean())}).round(3)


def fold_thresholds(values: pd.Series, labels: pd.Series, train: list, steps: int):
    """Thresholds calibrated on the ``train`` tools' best runs (``values``: tool -> value)."""
    known = [t for t in train if t in values]
    return calibrate_thresholds({t: [values[t]] for t in known},
                                {t: int(labels[t]) for t in known}, steps=steps).thresholds


def fold_constant(task: str, labels: pd.Series, train) -> int:
    """The best constant rating of the ``train`` tools' labels (``labels``: tool -> rating)."""
    return constant_ratings(pd.DataFrame({"task": task, "rating": labels[list(train)]}))[task]


def fold_rows(task: str, fold: int, fold_of: dict, labels: pd.Series, best: dict,
              steps: int, own_kind: bool = False) -> pd.DataFrame:
    """The held-out tools of ``fold`` rated from each kind's best runs (``best``: kind ->
    tool -> value) by thresholds calibrated on the training tools' ``web`` values (each
    kind's own values with ``own_kind``), and the training folds' constant rating
    (``labels``: tool -> rating)."""
    train = [t for t in labels.index if fold_of[t] != fold]
    constant = fold_constant(task, labels, train)
    test = sorted(t for t in labels.index if fold_of[t] == fold)
    rows = []
    for kind, values in best.items():
        thresholds = fold_thresholds(best[kind if own_kind else "web"], labels, train, steps)
        for tool, rating in zip(test, held_out_ratings(values, test, thresholds)):
            rows.append({"task": task, "fold": fold, "kind": kind, "tool": tool,
                         "truth": int(labels[tool]), "rating": rating, "constant": constant})
    return pd.DataFrame(rows)


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Per task and kind: Metric 1 of the rating and of the constant, mean and std over folds."""
    per_fold = rows.groupby(["task", "kind", "fold"]).apply(lambda g: pd.Series(
        {"physics_all": metric1(g.rating, g.truth), "constant": metric1(g.constant, g.truth)}))
    grouped = per_fold.groupby(["task", "kind"])
    return grouped.mean().join(grouped.std(ddof=0).add_suffix("_std")).round(4)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sim-dir", type=Path, required=True,
                        help="folder that keeps the candidates' runs (resumable)")
    parser.add_argument("--out", type=Path, required=True, help="the summary (csv)")
    parser.add_argument("--fold-seed", type=int, help="seed of the grouped folds "
                        "(default: params.yaml's validate.seed)")
    parser.add_argument("--tasks", nargs="+", help="default: the validate stage's")
    parser.add_argument("--own-kind", action="store_true", help="calibrate the thresholds "
                        "that rate each kind on the training tools' values of that kind")
    parser.add_argument("--shapes", type=Path, help="also write, per task, kind and true "
                        "rating, the best candidates' values and thinnest action parts (csv)")
    args = parser.parse_args()
    inputs = fold_inputs(args.fold_seed)
    p, labels, fold_of = inputs.p, inputs.labels, inputs.fold_of
    steps = inputs.learning.threshold_steps
    tables = inputs.candidate_tables()
    rows, shapes = [], {}
    for task in args.tasks or p.tasks:
        runs = {kind: candidate_runs(table, task, args.sim_dir / kind, p.workers,
                                     on_mismatch="raise") for kind, table in tables.items()}
        best = {kind: best_runs(tables[kind], kind_runs) for kind, kind_runs in runs.items()}
        rated = labels[labels.task == task].set_index("tool")["rating"]
        if args.shapes:
            shapes.update({(task, kind): best_shapes(tables[kind], kind_runs, rated)
                           for kind, kind_runs in runs.items()})
        rows += [fold_rows(task, fold, fold_of, rated, best, steps, args.own_kind)
                 for fold in range(p.folds)]
    table = summary(pd.concat(rows, ignore_index=True))
    table.to_csv(args.out)
    print(table.to_string())
    if args.shapes:
        pd.concat(shapes, names=["task", "kind"]).to_csv(args.shapes)


if __name__ == "__main__":
    main()
