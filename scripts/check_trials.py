"""Trials of the simulation check on the validate stage's folds (ToolWeb only, never a test set).

How many of the candidates the fold's task function ranks highest to simulate (``k``,
`ptool.assessment.choice`): every ToolWeb candidate of the candidates stage is simulated once
(trial 0, as a check runs it; kept in ``--sim-dir``, resumable), then for each fold and task
the training and held-out tools' values are read off those runs for k = 1, 2, 3, 5, 10, 20 and
every candidate (``all``), the chain thresholds calibrated on the training tools' values, and
the held-out tools rated. ``chain`` is the rule without the check (the task function's clipped
best mean), ``constant`` the training folds' constant rating. Metric 1 per task over all
held-out tools (the validate stage averages over folds, so the figures differ a little).

    python -m scripts.check_trials --sim-dir /tmp/check_runs --out check_trials.csv
    python -m scripts.check_trials --sim-dir /tmp/check_runs --fold-seed 1 --out seed1.csv

``--choose A.csv B.csv`` prints the k per task that ``learning.check_candidates`` holds, from
such tables: the smallest k of at most `MAX_K` whose mean over the tables is within
`TOLERANCE` of the best (``chain``: k = 0).

    python -m scripts.check_trials --choose reports/validation/trials_check_seed*.csv

``--statistics`` adds, for every k of at least 2, two rules that rate a tool by a less extreme
statistic of its k checked runs than their best (the pose is still the best run's): ``k=<k>
2nd``, the second-best run, and ``k=<k> top3``, the mean of the best three (`STATISTICS`).

``--rows R.parquet`` also keeps every held-out tool's rating by every rule; ``--nested
R.parquet`` then scores the choice itself: in each fold, k is chosen by that rule from the
other folds' held-out tools and the fold is rated with it (`nested`).

    python -m scripts.check_trials --nested reports/validation/trials_check_rows_seed0.parquet
"""
import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.evaluation.scans import load_scans
from ptool.evaluation.validation import (best_values, fit_fold_gp, fold_baselines, gp_tools,
                                         task_data)
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.learning.calibration import calibrate_thresholds, metric1, ratings_from_thresholds
from ptool.learning.stage import gp_settings, score_range
from ptool.sim.batch import simulate_many
from scripts.trial_inputs import ROOT, fold_inputs

KS = (1, 2, 3, 5, 10, 20, None)           # None: every candidate
MAX_K = 20                                # the most an assessment checks
TOLERANCE = 0.002                         # Metric 1 a smaller k may give up
# A tool's checked runs, best first -> the value it is rated by: the second-best run (the best
# where only one candidate was checked) and the mean of the best three (of all, where fewer).
STATISTICS = {"2nd": lambda best_first: best_first[min(1, len(best_first) - 1)],
              "top3": lambda best_first: best_first[:3].mean()}


def rule_name(k) -> str:
    """The name of the rule that checks a tool's ``k`` best-ranked candidates: ``chain`` for
    0 (none checked), ``k=all`` for None (every candidate), else ``k=<k>``."""
    return "chain" if k == 0 else f"k={k or 'all'}"


def candidate_runs(cands: pd.DataFrame, task: str, folder: Path, workers: int,
                   on_mismatch: str = "restart") -> pd.Series:
    """Trial 0 of every candidate (index: the candidates' index); a failed run: the floor.
    Runs in ``folder`` made by other code are replaced (``on_mismatch``, `simulate_many`'s)."""
    runs = simulate_many(cands, task, trials=1, out_dir=folder / task, workers=workers,
                         progress=True, on_invalid="fail", on_mismatch=on_mismatch)
    return runs["value"].fillna(score_range(task)[0])


def rankings(gp, cands: pd.DataFrame) -> tuple[pd.Series, dict]:
    """The task function's mean of every candidate (index: ``cands``') and each tool's
    candidates best first, as `ptool.assessment.choice` ranks them (tool -> index)."""
    mean = pd.Series(gp.predict(cands[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)),
                     index=cands.index)
    order = {tool: mean[rows].sort_values(ascending=False, kind="stable").index
             for tool, rows in cands.groupby("cloud").groups.items()}
    return mean, order


def checked_winner(order: pd.Index, runs: pd.Series, k) -> int:
    """The candidate that checking the first ``k`` of ``order`` (None: all) chooses: the first
    with the best run (``runs``: trial 0 of each candidate)."""
    return runs[order[:k]].idxmax()


def fold_values(gp, cands: pd.DataFrame, runs: pd.Series, task: str,
                statistics: bool = False) -> dict[str, dict]:
    """Each rule's value of every tool: rule -> tool -> value (with ``statistics``, the
    `STATISTICS` rules too)."""
    mean, orders = rankings(gp, cands)
    clipped = mean.clip(*score_range(task))
    summarised = [k for k in KS if statistics and (k is None or k >= 2)]
    values = {rule: {} for rule in [rule_name(k) for k in (0, *KS)]
              + [f"{rule_name(k)} {name}" for k in summarised for name in STATISTICS]}
    for tool, order in orders.items():
        values[rule_name(0)][tool] = float(clipped[order[0]])
        for k in KS:
            values[rule_name(k)][tool] = float(runs[checked_winner(order, runs, k)])
        for k in summarised:
            best_first = np.sort(runs[order[:k]].to_numpy())[::-1]
            for name, statistic in STATISTICS.items():
                values[f"{rule_name(k)} {name}"][tool] = float(statistic(best_first))
    return values


def fold_task_function(task, data, labels: pd.Series, fold_of, fold, settings) -> tuple:
    """One fold's training tools (a set), held-out tools (sorted), the training folds'
    constant rating and the fold's task function (``labels``: tool -> rating)."""
    train = {t for t in labels.index if fold_of[t] != fold}
    _, constant = fold_baselines(task, best_values(data.ptools), data.labels, train,
                                 settings["steps"])
    test = sorted(set(labels.index) - train)
    gp, _ = fit_fold_gp(data, gp_tools(data, test), settings["fit_size"], settings["seed"],
                        settings["gp"])
    return train, test, constant, gp


def held_out_ratings(value: dict, tools, thresholds) -> list[int]:
    """Each of ``tools`` rated by ``thresholds`` from its value in ``value`` (tool -> value);
    1 for a tool without one."""
    return [int(ratings_from_thresholds([value[t]], thresholds)[0]) if t in value else 1
            for t in tools]


def rule_rows(task, fold, values: dict, labels: pd.Series, train, test, constant,
              steps: int) -> pd.DataFrame:
    """Each rule's rating of the held-out tools ``test`` (``values``: rule -> tool -> value),
    by thresholds calibrated on the ``train`` tools' values against ``labels`` (tool ->
    rating); a tool without a value is rated 1. One row per tool and rule."""
    rows = []
    for rule, value in values.items():
        known = {t: [v] for t, v in value.items() if t in train}
        cal = calibrate_thresholds(known, {t: int(labels[t]) for t in known}, steps=steps)
        for tool, rating in zip(test, held_out_ratings(value, test, cal.thresholds)):
            rows.append({"task": task, "fold": fold, "tool": tool, "rule": rule,
                         "truth": int(labels[tool]), "rating": rating, "constant": constant})
    return pd.DataFrame(rows)


def fold_rows(task, data, fold_of, fold, cands, runs, settings,
              statistics: bool = False) -> pd.DataFrame:
    """Every rule's rating of the held-out tools of one fold (one row per tool and rule)."""
    labels = data.labels.set_index("tool")["rating"]
    train, test, constant, gp = fold_task_function(task, data, labels, fold_of, fold, settings)
    values = fold_values(gp, cands[cands.cloud.isin(labels.index)], runs, task, statistics)
    return rule_rows(task, fold, values, labels, train, test, constant, settings["steps"])


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Metric 1 per rule and task over all held-out tools, and the mean over tasks."""
    table = rows.groupby(["rule", "task"]).apply(lambda g: metric1(g.rating, g.truth)).unstack()
    chain = rows[rows.rule == rule_name(0)]
    table.loc["constant"] = chain.groupby("task").apply(lambda g: metric1(g.constant, g.truth))
    table["mean"] = table.mean(axis=1)
    return table.round(3)


def chosen_k(tables: list[pd.DataFrame]) -> dict[str, int]:
    """Per task, the smallest k (``chain``: 0; at most `MAX_K`) whose mean Metric 1 over
    ``tables`` (`summary`'s, one per split) is within `TOLERANCE` of the best such k's."""
    mean = sum(t.drop(columns="mean", errors="ignore") for t in tables) / len(tables)
    ks = {rule_name(k): k for k in (0, *KS) if k is not None and k <= MAX_K}
    mean = mean.loc[[rule for rule in ks if rule in mean.index]]
    return {task: min(ks[r] for r in mean.index if mean.loc[r, task] >= mean[task].max()
                      - TOLERANCE) for task in mean.columns}


def nested(rows: pd.DataFrame) -> pd.DataFrame:
    """Metric 1 per task (and the mean) of k chosen without the fold it rates: for each fold,
    `chosen_k` of the other folds' held-out tools (``rows`` as `fold_rows` gives them); beside
    it the training folds' constant rating."""
    rated = []
    for fold in sorted(rows.fold.unique()):
        k = chosen_k([summary(rows[rows.fold != fold])])
        rule = rows.task.map(lambda t: rule_name(k[t]))
        rated.append(rows[(rows.fold == fold) & (rows.rule == rule)])
    rated = pd.concat(rated)
    table = rated.groupby("task").apply(lambda g: pd.Series(
        {"nested": metric1(g.rating, g.truth), "constant": metric1(g.constant, g.truth)})).T
    table["mean"] = table.mean(axis=1)
    return table.round(3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sim-dir", type=Path,
                        help="folder that keeps the candidates' runs (resumable)")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--choose", type=Path, nargs="+", metavar="CSV",
                        help="print the k per task chosen from these tables, and stop")
    parser.add_argument("--rows", type=Path, help="also write every held-out tool's ratings")
    parser.add_argument("--nested", type=Path, metavar="ROWS",
                        help="print the nested choice's Metric 1 from a --rows file, and stop")
    parser.add_argument("--fold-seed", type=int, help="seed of the grouped folds "
                        "(default: params.yaml's validate.seed)")
    parser.add_argument("--tasks", nargs="+", help="default: the validate stage's")
    parser.add_argument("--threads", type=int, help="BLAS threads per fit")
    parser.add_argument("--statistics", action="store_true",
                        help="also rate by the second-best and the best three checked runs")
    args = parser.parse_args()
    if args.choose:
        print(chosen_k([pd.read_csv(f, index_col=0) for f in args.choose]))
        return
    if args.nested:
        print(nested(pd.read_parquet(args.nested)).to_string())
        return
    if args.sim_dir is None or args.out is None:
        parser.error("--sim-dir and --out are needed to run the trials")
    inputs = fold_inputs(args.fold_seed)
    p, learning, fold_of = inputs.p, inputs.learning, inputs.fold_of
    cands, _ = load_scans(ROOT / p.candidates_dir)
    rows = []
    for task in args.tasks or p.tasks:
        runs = candidate_runs(cands, task, args.sim_dir, p.workers)
        data = task_data(task, inputs.ptools, inputs.augmented, inputs.labels, ROOT / p.sim_dir,
                         ROOT / p.learning_dir)
        settings = {"steps": learning.threshold_steps, "fit_size": learning.fit_size,
                    "seed": p.seed, "gp": gp_settings(learning.gp, learning.length_scale_floor,
                                                      task)}
        if args.threads:
            settings["gp"]["n_threads"] = args.threads
        for fold in range(p.folds):
            rows.append(fold_rows(task, data, fold_of, fold, cands, runs, settings,
                                  args.statistics))
            print(task, fold, flush=True)
    rows = pd.concat(rows, ignore_index=True)
    if args.rows:
        rows.to_parquet(args.rows)
    table = summary(rows)
    table.to_csv(args.out)
    print(table.to_string())


if __name__ == "__main__":
    main()
