"""Trials of a task's length-scale floor under the simulation check (validate stage's folds;
ToolWeb only, never a test set).

With the check (`ptool.assessment.choice`), a tool is rated by the simulated value of the
candidates its fold's task function ranks highest, so the task function's values matter only
through that ranking. Here, for each floor (``--floors``, in standard deviations of each input)
and each split (``--fold-seeds``), every fold's task function is fitted with that floor and the
held-out tools are rated by checking their best-ranked ``k`` candidates (``learning.
check_candidates``'s k and the other rules of `scripts.check_trials`), from one run of every
ToolWeb candidate (trial 0, kept in ``--sim-dir``, resumable, shared with `scripts.check_trials`).
Writes, per floor, split and rule, Metric 1 of each fold and their mean, as the validate stage
reports it.

    python -m scripts.floor_trials --task scooping_grains --floors 0.01 3 --fold-seeds 0 1 \\
        --sim-dir /tmp/check_runs --out reports/validation/trials_floor_check.csv

``--choose CSV`` prints, for each of ``--floors``, the k that `scripts.check_trials.chosen_k`
chooses from such a table (each split's mean over folds is one table), and stops:

    python -m scripts.floor_trials --task scooping_grains --floors 3 \\
        --choose reports/validation/trials_floor_check.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from ptool.evaluation.scans import load_scans
from ptool.evaluation.validation import grouped_folds, task_data
from ptool.learning.calibration import metric1
from ptool.learning.stage import gp_settings
from scripts.check_trials import candidate_runs, chosen_k, fold_rows
from scripts.trial_inputs import ROOT, fold_inputs


def floor_rows(task: str, data, floor: float, fold_seed: int, cands: pd.DataFrame,
               runs: pd.Series, inputs, threads: int | None) -> pd.DataFrame:
    """Every rule's rating of every held-out tool (`scripts.check_trials.fold_rows`) with the
    fold task functions fitted at length-scale ``floor``, on the split seeded ``fold_seed``
    (``data``: the task's `task_data`)."""
    p, learning = inputs.p, inputs.learning
    gp = gp_settings(learning.gp, {task: floor}, task)
    if threads:
        gp["n_threads"] = threads
    settings = {"steps": learning.threshold_steps, "fit_size": learning.fit_size,
                "seed": p.seed, "gp": gp}
    fold_of = grouped_folds(inputs.labels.tool.unique(), p.folds, fold_seed)
    rows = [fold_rows(task, data, fold_of, fold, cands, runs, settings) for fold in range(p.folds)]
    return pd.concat(rows, ignore_index=True).assign(floor=floor, fold_seed=fold_seed)


def fold_table(rows: pd.DataFrame, keys=("floor", "fold_seed", "rule")) -> pd.DataFrame:
    """Metric 1 per ``keys`` (columns of ``rows``: a floor, split and rule) and fold, the mean
    over folds, and the constant's."""
    keys = list(keys)
    per_fold = rows.groupby(keys + ["fold"]).apply(
        lambda g: metric1(g.rating, g.truth)).unstack("fold")
    per_fold.columns = [f"fold{c}" for c in per_fold.columns]
    per_fold["mean"] = per_fold.mean(axis=1)
    constant = rows.groupby(keys + ["fold"]).apply(
        lambda g: metric1(g.constant, g.truth)).groupby(keys).mean()
    return per_fold.assign(constant=constant).round(4).reset_index()


def chosen_at(table: pd.DataFrame, task: str, floor: float) -> int:
    """The k `chosen_k` chooses for ``task`` at ``floor`` from ``table`` (`fold_table`'s), one
    split's mean over folds per table."""
    at = table[table.floor == floor]
    if at.empty:
        raise SystemExit(f"the table has no trial at floor {floor}")
    splits = [g.set_index("rule")[["mean"]].rename(columns={"mean": task})
              for _, g in at.groupby("fold_seed")]
    return chosen_k(splits)[task]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", required=True)
    parser.add_argument("--floors", type=float, nargs="+", required=True)
    parser.add_argument("--fold-seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--sim-dir", type=Path,
                        help="folder that keeps the candidates' runs (resumable)")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--choose", type=Path, metavar="CSV",
                        help="print the k chosen at each floor from this table, and stop")
    parser.add_argument("--threads", type=int, help="BLAS threads per fit")
    args = parser.parse_args()
    if args.choose:
        table = pd.read_csv(args.choose)
        print({floor: chosen_at(table, args.task, floor) for floor in args.floors})
        return
    if args.sim_dir is None or args.out is None:
        parser.error("--sim-dir and --out are needed to run the trials")
    inputs = fold_inputs()
    cands, _ = load_scans(ROOT / inputs.p.candidates_dir)
    runs = candidate_runs(cands, args.task, args.sim_dir, inputs.p.workers)
    data = task_data(args.task, inputs.ptools, inputs.augmented, inputs.labels,
                     ROOT / inputs.p.sim_dir, ROOT / inputs.p.learning_dir)  # read once
    rows = pd.concat([floor_rows(args.task, data, floor, seed, cands, runs, inputs, args.threads)
                      for floor in args.floors for seed in args.fold_seeds], ignore_index=True)
    table = fold_table(rows)
    table.to_csv(args.out, index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
