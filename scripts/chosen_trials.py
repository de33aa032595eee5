"""Trials of how many runs value the candidate a tool is rated by (validate stage's folds;
ToolWeb only, never a test set).

With the check (`ptool.assessment.choice`), the ``k`` candidates a fold's task function ranks
highest (``learning.check_candidates``) are each run once (trial 0, the nominal placement) and
the best rates the tool. Here that chosen candidate is also run with placement jitter (trials
1.., as the simulate stage runs the training p-tools) and valued by the mean of its first ``n``
runs, a failed run at the score's floor, for each ``n`` of ``--trials`` (1: trial 0 alone, the
committed rule). Writes, per split (``--fold-seeds``) and ``n``, Metric 1 of each fold and their
mean, as the validate stage reports it, beside the constant's. Runs are kept in ``--sim-dir``
(resumable; trial 0 of every candidate is shared with `scripts.check_trials`).

    python -m scripts.chosen_trials --task rolling_dough --trials 1 3 --fold-seeds 2 0 1 \\
        --sim-dir /tmp/check_runs --out reports/validation/trials_chosen_runs.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from ptool.evaluation.scans import load_scans
from ptool.evaluation.validation import grouped_folds, task_data
from ptool.learning.stage import checked_candidates, gp_settings, score_range
from ptool.sim.batch import simulate_many
from scripts.check_trials import (candidate_runs, checked_winner, fold_task_function, rankings,
                                  rule_rows)
from scripts.floor_trials import fold_table
from scripts.trial_inputs import ROOT, fold_inputs


def winners(gp, cands: pd.DataFrame, runs: pd.Series, k: int) -> pd.Series:
    """Each tool's chosen candidate (index: tool; value: its ``cands`` index) when its ``k``
    best-ranked candidates are checked by their trial-0 runs (``runs``)."""
    _, orders = rankings(gp, cands)
    return pd.Series({tool: checked_winner(order, runs, k) for tool, order in orders.items()})


def mean_of_runs(runs: pd.DataFrame, n: int, floor: float) -> pd.Series:
    """Each p-tool's mean over its first ``n`` runs (``runs``: `simulate_many`'s value_0..),
    a failed run at ``floor``."""
    return runs[[f"value_{t}" for t in range(n)]].fillna(floor).mean(axis=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", required=True)
    parser.add_argument("--trials", type=int, nargs="+", default=[1, 3])
    parser.add_argument("--fold-seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--k", type=int, help="default: learning.check_candidates' (at least 1)")
    parser.add_argument("--sim-dir", type=Path, required=True,
                        help="folder that keeps the candidates' runs (resumable)")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    if min(args.trials) < 1:
        parser.error("--trials must be at least 1")
    inputs = fold_inputs()
    p, learning, task = inputs.p, inputs.learning, args.task
    k = args.k or checked_candidates(learning.check_candidates, task)
    if k < 1:
        parser.error(f"{task} checks no candidate (k = 0); give --k")
    cands, _ = load_scans(ROOT / p.candidates_dir)
    runs = candidate_runs(cands, task, args.sim_dir, p.workers)
    data = task_data(task, inputs.ptools, inputs.augmented, inputs.labels,
                     ROOT / p.sim_dir, ROOT / p.learning_dir)
    labels = data.labels.set_index("tool")["rating"]
    rated = cands[cands.cloud.isin(labels.index)]
    settings = {"steps": learning.threshold_steps, "fit_size": learning.fit_size,
                "seed": p.seed, "gp": gp_settings(learning.gp, learning.length_scale_floor, task)}
    folds = []
    for seed in args.fold_seeds:
        fold_of = grouped_folds(inputs.labels.tool.unique(), p.folds, seed)
        for fold in range(p.folds):
            train, test, constant, gp = fold_task_function(task, data, labels, fold_of,
                                                           fold, settings)
            folds.append((seed, fold, train, test, constant, winners(gp, rated, runs, k)))
            print(f"split {seed} fold {fold}: task function fitted", flush=True)
    chosen = sorted(set().union(*(set(f[-1]) for f in folds)))
    repeated = simulate_many(cands.loc[chosen], task, trials=max(args.trials),
                             out_dir=args.sim_dir / f"{task}_chosen", workers=p.workers,
                             progress=True, on_invalid="fail", on_mismatch="restart")
    means = {n: mean_of_runs(repeated, n, score_range(task)[0]) for n in args.trials}
    rows = []
    for seed, fold, train, test, constant, win in folds:
        values = {f"trials={n}": dict(zip(win.index, means[n][win].to_numpy()))
                  for n in args.trials}
        rows.append(rule_rows(task, fold, values, labels, train, test, constant,
                              settings["steps"]).assign(fold_seed=seed))
    table = fold_table(pd.concat(rows, ignore_index=True), keys=("fold_seed", "rule"))
    table.insert(0, "task", task)
    table.to_csv(args.out, index=False)
    print(table.to_string(index=False))


if __name__ == "__main__":
    main()
