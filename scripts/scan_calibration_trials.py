"""Trials of calibrating the chain's thresholds on scans too (validate stage's folds; ToolWeb only).

The shipped model's thresholds are calibrated on the training tools' chosen values from their
clean clouds, but a robot rates scans, and a one-sided scan's values differ (a scanned rolling
pin rolls about half as far). Here each fold's chain thresholds are calibrated three ways on
the training tools alone: on their clean clouds (``web``, as the validate stage does), on their
simulated Kinect scans (``kinect``), and on both, each (tool, kind) one observation with the
tool's label (``pooled``). Every held-out tool is then rated from its clean cloud and from its
scan by each. Folds, task functions, checks and seeds are the validate stage's, so the rows
of rule ``web`` reproduce its ``ours`` column (``summary.csv`` from clean clouds,
``summary_kinect.csv`` from scans). Prints Metric 1 per task, mean over folds, writes every
held-out rating (``--out``) and optionally that table (``--summary``).

The checks of both kinds start from the validate stage's own (``validate.checks_dir``) and are
kept in ``--checks-dir`` (one file per task and kind, `ptool.learning.stage.save_checks`), so a
second run re-simulates nothing. They are keyed by candidate, p-tool and seed only: empty the
folder, and re-run the validate stage (`dvc repro validate`), after a change to the task worlds.

    python -m scripts.scan_calibration_trials --checks-dir /tmp/scan_checks --out trials.parquet \
        --summary reports/validation/trials_scan_calibration.csv
"""
from pathlib import Path

import pandas as pd

from ptool.assessment.choice import chosen_values
from ptool.evaluation.scans import load_scans
from ptool.evaluation.validation import fit_fold_gp, gp_tools, task_data
from ptool.learning.calibration import calibrate_thresholds, metric1, ratings_from_thresholds
from ptool.learning.stage import (checked_candidates, checked_trials, gp_settings, load_checks,
                                  save_checks, score_range)
from scripts.trial_inputs import ROOT, fold_inputs, trial_parser

KINDS = ("web", "kinect")


def rule_thresholds(chosen: dict, train: list[str], labels: pd.Series, steps: int) -> dict:
    """Each rule's thresholds from the training tools' chosen values (``chosen``: kind ->
    `chosen_values` table, index: tool)."""
    def calibrate(kinds):
        values = {(t, k): [chosen[k].value[t]] for k in kinds for t in train
                  if t in chosen[k].index}
        return calibrate_thresholds(values, {key: int(labels[key[0]]) for key in values},
                                    steps=steps).thresholds
    return {"web": calibrate(("web",)), "kinect": calibrate(("kinect",)),
            "pooled": calibrate(KINDS)}


def fold_rows(task, data, fold_of, fold, scans, checked, settings) -> pd.DataFrame:
    """Every rule's rating of the held-out tools of one fold from each kind of scan (one row
    per tool, kind and rule; an unassessed tool is rated 1, as in the validate stage)."""
    labels = data.labels.set_index("tool")["rating"]
    train = sorted(t for t in labels.index if fold_of.get(t, -1) != fold)
    test = sorted(t for t in labels.index if fold_of.get(t) == fold)
    gp, _ = fit_fold_gp(data, gp_tools(data, test), settings["fit_size"], settings["seed"],
                        settings["gp"])
    chosen = {}
    for kind in KINDS:
        table = scans[kind][scans[kind].cloud.isin(labels.index)]
        chosen[kind] = chosen_values(table, gp, task, settings["k"], score_range(task),
                                     settings["seed"], settings["workers"], checked[kind],
                                     settings["trials"])
    thresholds = rule_thresholds(chosen, train, labels, settings["steps"])
    rows = []
    for kind in KINDS:
        for rule, cuts in thresholds.items():
            for tool in test:
                rating = int(ratings_from_thresholds([chosen[kind].value[tool]], cuts)[0]) \
                    if tool in chosen[kind].index else 1
                rows.append({"task": task, "fold": fold, "tool": tool, "kind": kind,
                             "rule": rule, "truth": int(labels[tool]), "rating": rating})
    return pd.DataFrame(rows)


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Metric 1 per (kind, rule) and task, mean over folds, and pooled over tasks per fold."""
    per_fold = rows.groupby(["kind", "rule", "task", "fold"]).apply(
        lambda g: metric1(g.rating, g.truth)).rename("m1").reset_index()
    pooled = rows.groupby(["kind", "rule", "fold"]).apply(
        lambda g: metric1(g.rating, g.truth)).rename("m1").reset_index().assign(task="pooled")
    table = pd.concat([per_fold, pooled]).groupby(["kind", "rule", "task"]).m1.mean()
    return table.unstack("task").round(4)


def main():
    parser = trial_parser(__doc__)
    parser.add_argument("--checks-dir", type=Path, required=True,
                        help="folder that keeps both kinds' checks (reused by a second run)")
    args = parser.parse_args()
    inputs = fold_inputs()
    p, learning = inputs.p, inputs.learning
    scans = {"web": load_scans(ROOT / p.candidates_dir)[0],
             "kinect": load_scans(ROOT / p.kinect_candidates_dir)[0]}
    args.checks_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for task in args.tasks or p.tasks:
        data = task_data(task, inputs.ptools, inputs.augmented, inputs.labels, ROOT / p.sim_dir,
                         ROOT / p.learning_dir)
        settings = {"steps": learning.threshold_steps, "fit_size": learning.fit_size,
                    "seed": p.seed, "workers": p.workers,
                    "k": checked_candidates(learning.check_candidates, task),
                    "trials": checked_trials(learning.check_trials, task),
                    "gp": gp_settings(learning.gp, learning.length_scale_floor, task)}
        files = {kind: args.checks_dir / f"{task}_{kind}.parquet" for kind in KINDS}
        checked = {kind: load_checks(files[kind], scans[kind], p.seed)
                   | inputs.stage_checks(task, kind, scans[kind]) for kind in KINDS}
        for fold in range(p.folds):
            rows.append(fold_rows(task, data, inputs.fold_of, fold, scans, checked, settings))
            for kind in KINDS:
                save_checks(checked[kind], scans[kind], p.seed, files[kind])
            print(task, fold, {kind: len(c) for kind, c in checked.items()}, flush=True)
    rows = pd.concat(rows, ignore_index=True)
    rows.to_parquet(args.out)
    table = summary(rows)
    if args.summary:
        table.to_csv(args.summary)
    print(table.to_string())


if __name__ == "__main__":
    main()
