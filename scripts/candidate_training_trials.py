"""Trial: the task function also learns from automatic candidates (validate stage's folds;
ToolWeb only, never a test set).

A fold's task function learns from ToolWeb's own p-tools and augmented ones, never from the
candidates automatic segmentation makes of a cloud or a scan, which are what it ranks. Here, for
each ``--added`` n, n candidates drawn (seeded) from the training-fold tools' candidates of the
clean clouds (candidates stage) and the simulated Kinect scans (kinect_candidates stage),
pooled, are added to the fold's training set (`ptool.evaluation.validation.fit_fold_gp`'s extra rows),
each valued by its trial-0 run (kept in ``--sim-dir``/<kind>, resumable, shared with
`scripts.candidate_physics`; a failed run at the score's floor). Held-out tools are rated from
each kind by checking their ``learning.check_candidates`` best-ranked candidates (the best
trial-0 run rates the tool), through thresholds calibrated on the training tools' clean-cloud
values, as the validate stage does. Only tasks whose check is of that kind can be tried (at
least one candidate checked, valued by one run: not hammering, which checks none, nor rolling,
valued by three). n = 0 is then the
committed chain (`scripts.check_trials`' ``k=<k>`` row). The training tools' checked values
come from a task function that learnt some of their candidates' runs, the held-out tools' not,
which may bias the thresholds. Writes Metric 1 per task, kind and n over all held-out tools
(check_trials' figure) and the mean over folds (the stage's).

    python -m scripts.candidate_training_trials --tasks cutting_lasagna --sim-dir DIR \\
        --added 0 1000 --fold-seed 0 --out F.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from ptool.evaluation.validation import fit_fold_gp, gp_tools, task_data
from ptool.learning.calibration import metric1
from ptool.learning.gp import TaskFunction
from ptool.learning.stage import gp_settings
from scripts.candidate_physics import fold_constant, fold_thresholds
from scripts.check_trials import candidate_runs, checked_winner, held_out_ratings, rankings
from scripts.trial_inputs import ROOT, fold_inputs


def added_rows(tables: dict, runs: dict, clouds: set, n: int, seed: int) -> pd.DataFrame:
    """``n`` candidates drawn (``seed``) from every kind's candidates of ``clouds``
    (``tables``, ``runs``: kind -> candidates, their trial-0 values), with ``value``."""
    pooled = pd.concat([tables[kind][tables[kind].cloud.isin(clouds)]
                        .assign(value=runs[kind]) for kind in tables], ignore_index=True)
    return pooled.sample(min(n, len(pooled)), random_state=seed) if n else pooled.iloc[:0]


def fold_gp(data, tables: dict, runs: dict, clouds: set, n: int, settings: dict) -> TaskFunction:
    """The fold's task function fitted on ``clouds`` (`fit_fold_gp`) and ``n`` added
    candidates (`added_rows`)."""
    extra = added_rows(tables, runs, clouds, n, settings["seed"])
    return fit_fold_gp(data, clouds, settings["fit_size"], settings["seed"], settings["gp"],
                       extra)[0]


def checked_values(gp, table: pd.DataFrame, runs: pd.Series, k: int) -> dict:
    """Each tool's value: the best trial-0 run of its ``k`` best-ranked candidates."""
    _, orders = rankings(gp, table)
    return {tool: float(runs[checked_winner(order, runs, k)]) for tool, order in orders.items()}


def fold_rows(task, data, tables, runs, fold_of, fold, n, k, settings) -> pd.DataFrame:
    """The held-out tools of ``fold`` (``fold_of``: tool -> fold) rated from each kind's
    candidates (``tables``, ``runs``: kind -> candidates, their trial-0 values) by checking
    their ``k`` best-ranked, with ``n`` candidates added to the task function's rows; one row
    per tool and kind (``settings``: steps, fit_size, seed, gp)."""
    labels = data.labels.set_index("tool")["rating"]
    train = {t for t in labels.index if fold_of[t] != fold}
    test = sorted(set(labels.index) - train)
    constant = fold_constant(task, labels, sorted(train))
    gp = fold_gp(data, tables, runs, gp_tools(data, test), n, settings)
    values = {kind: checked_values(gp, tables[kind][tables[kind].cloud.isin(labels.index)],
                                   runs[kind], k) for kind in tables}
    thresholds = fold_thresholds(pd.Series(values["web"]), labels, sorted(train),
                                 settings["steps"])
    return pd.DataFrame([{"task": task, "added": n, "fold": fold, "kind": kind, "tool": tool,
                          "truth": int(labels[tool]), "rating": rating, "constant": constant}
                         for kind in tables
                         for tool, rating in zip(test, held_out_ratings(values[kind], test,
                                                                        thresholds))])


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Per task, kind and n: Metric 1 over all held-out tools and the mean over folds, beside
    the constant's."""
    keys = ["task", "kind", "added"]
    pooled = rows.groupby(keys).apply(lambda g: pd.Series(
        {"all_tools": metric1(g.rating, g.truth), "constant": metric1(g.constant, g.truth)}))
    folds = rows.groupby(keys + ["fold"]).apply(lambda g: metric1(g.rating, g.truth))
    return pooled.assign(fold_mean=folds.groupby(keys).mean()).round(4)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sim-dir", type=Path, required=True,
                        help="folder that keeps the candidates' runs (resumable)")
    parser.add_argument("--out", type=Path, required=True, help="the summary (csv)")
    parser.add_argument("--added", type=int, nargs="+", default=[0, 1000],
                        help="how many candidates to add to each fold's training set")
    parser.add_argument("--fold-seed", type=int, help="seed of the grouped folds "
                        "(default: params.yaml's validate.seed)")
    parser.add_argument("--tasks", nargs="+", help="default: the validate stage's")
    args = parser.parse_args()
    inputs = fold_inputs(args.fold_seed)
    p, learning = inputs.p, inputs.learning
    tasks = args.tasks or p.tasks
    unsupported = [t for t in tasks if learning.check_candidates[t] < 1
                   or learning.check_trials[t] != 1]
    if unsupported:
        parser.error(f"{unsupported}: their check is not one run of at least one candidate")
    tables = inputs.candidate_tables()
    rows = []
    for task in tasks:
        runs = {kind: candidate_runs(table, task, args.sim_dir / kind, p.workers,
                                     on_mismatch="raise") for kind, table in tables.items()}
        data = task_data(task, inputs.ptools, inputs.augmented, inputs.labels,
                         ROOT / p.sim_dir, ROOT / p.learning_dir)
        settings = {"steps": learning.threshold_steps, "fit_size": learning.fit_size,
                    "seed": p.seed, "gp": gp_settings(learning.gp, learning.length_scale_floor,
                                                      task)}
        k = learning.check_candidates[task]
        for n in args.added:
            for fold in range(p.folds):
                rows.append(fold_rows(task, data, tables, runs, inputs.fold_of, fold, n, k,
                                      settings))
                print(task, n, fold, flush=True)
    table = summary(pd.concat(rows, ignore_index=True))
    table.to_csv(args.out)
    print(table.to_string())


if __name__ == "__main__":
    main()
