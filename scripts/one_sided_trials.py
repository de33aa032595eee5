"""Trial of completing one-sided scans before fitting (validate stage's folds; ToolWeb only).

A one-sided scan's fits differ from its web model's: the fit error compares the fitted surface
with the points both ways, so a closed superquadric whose underside no point sees loses to a
flatter one or to an open superparaboloid (a scanned bottle becomes a trough that scoops).
Here every labelled ToolWeb tool's simulated Kinect scan (the kinect_candidates stage's
``clouds/``) is assessed again with each convex segment completed by its mirror image
(`ptool.assessment.completion`; the scanner looks down, view +z) and rated in the validate
stage's folds beside its shipped assessment. Folds, task functions, thresholds (calibrated
on the clean clouds), checks and seeds are the validate stage's, so the rows of kind
``kinect`` reproduce its ``ours`` column in ``summary_kinect.csv`` (``web``: ``summary.csv``).
ScW is left out. Prints Metric 1 per task and pooled, mean over folds; writes every held-out
rating (``--out``) and optionally that table (``--summary``).

The completed candidates and their checks are kept in ``--work-dir``, so a second run re-fits
and re-simulates nothing; the shipped scans' and clean clouds' checks are the validate stage's
own (``validate.checks_dir``). Checks are keyed by candidate, p-tool and seed only: empty the
folder, and re-run the validate stage (`dvc repro validate`), after a change to the task worlds or
to the scans.

    python -m scripts.one_sided_trials --work-dir /tmp/one_sided --out rows.parquet \
        --tasks rolling_dough scooping_grains
"""
from pathlib import Path

import pandas as pd

from ptool.evaluation.scans import assess_clouds, load_scans, save_scans
from ptool.evaluation.validation import ScanSet, rate_fold, task_data
from ptool.learning.calibration import metric1
from ptool.learning.stage import (checked_candidates, checked_trials, gp_settings, load_checks,
                                 save_checks)
from scripts.trial_inputs import ROOT, fold_inputs, trial_parser

VIEW = (0.0, 0.0, 1.0)       # the simulated scanner's arc is above the table (`ptool.data.kinect`)


def completed_scans(work_dir: Path, scans_dir: Path, masses: pd.Series, seed: int,
                    workers: int) -> pd.DataFrame:
    """Every scan's candidate table with its convex segments completed (fitted once, then
    read from ``work_dir``/completed)."""
    folder = work_dir / "completed"
    if not (folder / "toolweb.parquet").is_file():
        clouds = {tool: (scans_dir / f"{tool}.ply", mass) for tool, mass in masses.items()
                  if (scans_dir / f"{tool}.ply").is_file()}
        save_scans(folder, *assess_clouds(clouds, seed, workers, view=VIEW))
    return load_scans(folder)[0]


def method_means(rows: pd.DataFrame, methods) -> pd.DataFrame:
    """Metric 1 of each of ``methods`` (rating columns of ``rows``) per kind and task, mean over
    folds, and pooled over tasks per fold (an unassessed tool counts as rated 1, as in the
    validate stage); one row per (kind, task), one column per method."""
    def per_method(g):
        return pd.Series({m: metric1(g[m].fillna(1).astype(int), g.truth) for m in methods})
    per_fold = rows.groupby(["kind", "task", "fold"]).apply(per_method).reset_index()
    pooled = rows.groupby(["kind", "fold"]).apply(per_method).reset_index()
    table = pd.concat([per_fold, pooled.assign(task="pooled")])
    return table.groupby(["kind", "task"])[list(methods)].mean().round(4)


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """`method_means` of ``ours`` alone, one row per kind and one column per task."""
    return method_means(rows, ("ours",))["ours"].unstack("task")


def rate_tables(inputs, tables: dict, work_dir: Path, tasks,
                calibrate_on: str = "web") -> pd.DataFrame:
    """Every held-out rating of the validate stage's folds (its task functions, checks and
    seeds; the chain's thresholds calibrated on the ``calibrate_on`` kind's training tools)
    from each kind's candidate table in ``tables``; checks not run by the stage are run and
    kept in ``work_dir``/checks."""
    p, learning = inputs.p, inputs.learning
    settings = {"threshold_steps": learning.threshold_steps, "fit_size": learning.fit_size,
                "seed": p.seed, "scw_ideal_tools": p.scw_ideal_tools, "scw_nu": p.scw_nu,
                "workers": p.workers}
    (work_dir / "checks").mkdir(parents=True, exist_ok=True)
    rows = []
    for task in tasks or p.tasks:
        data = task_data(task, inputs.ptools, inputs.augmented, inputs.labels, ROOT / p.sim_dir,
                         ROOT / p.learning_dir)
        settings["gp"] = gp_settings(learning.gp, learning.length_scale_floor, task)
        settings["check_candidates"] = checked_candidates(learning.check_candidates, task)
        settings["check_trials"] = checked_trials(learning.check_trials, task)
        files = {kind: work_dir / "checks" / f"{task}_{kind}.parquet" for kind in tables}
        sets = {kind: ScanSet(table, {}, load_checks(files[kind], table, p.seed)
                              | inputs.stage_checks(task, kind, table))
                for kind, table in tables.items()}
        for fold in range(p.folds):
            rated = rate_fold(task, data, inputs.fold_of, fold, sets, {}, settings, calibrate_on)
            rows += [frame.assign(kind=kind) for kind, frame in rated.items()]
            for kind, scan in sets.items():
                save_checks(scan.checked, scan.table, p.seed, files[kind])
            print(task, fold, {kind: len(scan.checked) for kind, scan in sets.items()}, flush=True)
    return pd.concat(rows, ignore_index=True)


def write_summary(rows: pd.DataFrame, args, summarise=summary) -> None:
    """Write ``rows`` to ``args.out``, print their summary (``summarise``'s table) and write it
    to ``args.summary``."""
    rows.to_parquet(args.out)
    table = summarise(rows)
    if args.summary:
        table.to_csv(args.summary)
    print(table.to_string())


def main():
    args = trial_parser(__doc__, "folder that keeps the completed candidates and their checks").parse_args()
    inputs = fold_inputs()
    p = inputs.p
    masses = inputs.labels.groupby("tool").mass_kg.first()
    tables = {"web": load_scans(ROOT / p.candidates_dir)[0],
              "kinect": load_scans(ROOT / p.kinect_candidates_dir)[0],
              "completed": completed_scans(args.work_dir, ROOT / p.kinect_candidates_dir / "clouds",
                                           masses, p.seed, p.workers)}
    write_summary(rate_tables(inputs, tables, args.work_dir, args.tasks), args)


if __name__ == "__main__":
    main()
