"""Trial of keeping each segment's fit nearest the points (the validate stage's folds).

ToolWeb only, never a test set.

`fit_superquadric` fits each segment from several starts and keeps, among the fits whose fit
error is within `SELECT_TOLERANCE` of the lowest, the one nearest the points. The fit error
also scores the fitted surface's distance to the points (1.5 per mm), so on a one-sided scan
a round fit, whose underside no point sees, loses to a flat one that lies farther from the
points. Here every labelled ToolWeb tool's clean cloud and simulated Kinect scan is assessed
again with the nearest of its usable fits kept whatever its fit error (`NEAREST_TOLERANCE`
for ``SELECT_TOLERANCE``; in every fit of the assessment, its segmentation's scoring
included; the training p-tools are the stage's), and rated in the validate stage's folds (kinds
``web_nearest``, ``kinect_nearest``; the chain's thresholds calibrated on ``web_nearest``, as
the stage would calibrate on its clean clouds; `scripts.one_sided_trials.rate_tables`), to
compare with the stage's ``summary.csv`` and ``summary_kinect.csv``. A candidate holding a
p-tool the stage checked reuses its run.

    python -m scripts.selection_trials --work-dir /tmp/nearest --out rows.parquet
    python -m scripts.selection_trials --work-dir /tmp/nearest --out rows.parquet \\
        --tasks rolling_dough --fold-seed 1 --with-committed     # beside the stages' own

``--shares`` prints, per category, the share of candidates whose action part is a
superparaboloid in the stages' tables and in ``--work-dir``'s (once assessed), and stops.
"""
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

import ptool.geometry.fitting as fitting
from ptool.data.labels import category
from ptool.evaluation.scans import assess_clouds, load_scans, save_scans
from ptool.learning.stage import ptool_keys
from ptool.pipeline.params import load_params
from scripts.one_sided_trials import rate_tables, write_summary
from scripts.trial_inputs import ROOT, fold_inputs, trial_parser

# Every finite fit error is within this factor of the lowest (the largest is 1.5 ** 100, about
# 4e17); an infinite one, a fit the fitting calls unusable, is not.
NEAREST_TOLERANCE = 1e200


@contextmanager
def nearest_fits():
    """Within it, `fit_superquadric` keeps each segment's nearest usable fit (in the worker
    processes it forks too)."""
    tolerance, fitting.SELECT_TOLERANCE = fitting.SELECT_TOLERANCE, NEAREST_TOLERANCE
    try:
        yield
    finally:
        fitting.SELECT_TOLERANCE = tolerance


def nearest_assessment(folder: Path, clouds: dict, seed: int, workers: int) -> pd.DataFrame:
    """The candidate table of ``clouds`` (tool -> (path, mass kg)) with every segment's nearest
    usable fit kept, assessed once and then read from ``folder``."""
    if not (folder / "toolweb.parquet").is_file():
        with nearest_fits():
            save_scans(folder, *assess_clouds(clouds, seed, workers))
    return load_scans(folder)[0]


def checks_by_key(stage_file: Path, table: pd.DataFrame, seed: int) -> pd.DataFrame:
    """The stage's checks in ``stage_file`` (of another table) as rows of ``table`` that hold
    the same p-tool, in `scripts.one_sided_trials`' checks format."""
    if not stage_file.is_file():
        return pd.DataFrame(columns=["row", "key", "seed", "value", "reason"])
    runs = pd.read_parquet(stage_file)
    runs = runs[runs.seed == seed].drop_duplicates("key").set_index("key")
    keys = ptool_keys(table)
    found = keys[keys.isin(runs.index)]
    return pd.DataFrame({"row": found.index.to_numpy(dtype=np.int64), "key": found.to_numpy(),
                         "seed": seed, "value": runs.value.loc[found].to_numpy(),
                         "reason": runs.reason.loc[found].to_numpy()})


def open_shares(tables: dict) -> pd.DataFrame:
    """Per category (rows) and table (columns; ``tables``: name -> candidate table), the share
    of candidates whose action part is a superparaboloid."""
    return pd.DataFrame({name: (t.action_kind == "superparaboloid").groupby(t.cloud.map(category))
                         .mean() for name, t in tables.items()}).round(2)


def main():
    parser = trial_parser(__doc__, "folder that keeps the new candidates and their checks")
    parser.add_argument("--shares", action="store_true",
                        help="print the superparaboloid shares of the assessed tables and stop")
    parser.add_argument("--fold-seed", type=int, help="seed of the grouped folds "
                        "(default: params.yaml's validate.seed)")
    parser.add_argument("--with-committed", action="store_true", help="also rate the stages' "
                        "own candidates (kinds web, kinect) in the same folds")
    args = parser.parse_args()
    if args.shares:
        p = load_params("validate", ROOT / "params.yaml")
        print(open_shares({f"{kind}_{name}": load_scans(folder)[0]
                           for kind, stage in (("web", p.candidates_dir),
                                               ("kinect", p.kinect_candidates_dir))
                           for name, folder in (("committed", ROOT / stage),
                                                ("nearest", args.work_dir / kind))}).to_string())
        return
    inputs = fold_inputs(args.fold_seed)
    p = inputs.p
    masses = inputs.labels.groupby("tool").mass_kg.first()
    scans_dir = ROOT / p.kinect_candidates_dir / "clouds"
    sources = {"web": {t: (ROOT / p.raw_dir / "toolweb" / f"{t}.ply", m) for t, m in masses.items()},
               "kinect": {t: (scans_dir / f"{t}.ply", m) for t, m in masses.items()
                          if (scans_dir / f"{t}.ply").is_file()}}
    tables = {}
    (args.work_dir / "checks").mkdir(parents=True, exist_ok=True)
    for kind, clouds in sources.items():
        table = nearest_assessment(args.work_dir / kind, clouds, p.seed, p.workers)
        tables[f"{kind}_nearest"] = table
        for task in args.tasks or p.tasks:
            own = args.work_dir / "checks" / f"{task}_{kind}_nearest.parquet"
            if not own.is_file():
                stage = ROOT / p.checks_dir / f"{task}_{kind}.parquet"
                checks_by_key(stage, table, p.seed).to_parquet(own)
    rows = [rate_tables(inputs, tables, args.work_dir, args.tasks, "web_nearest")]
    if args.with_committed:
        rows.append(rate_tables(inputs, inputs.candidate_tables(), args.work_dir, args.tasks))
    write_summary(pd.concat(rows, ignore_index=True), args)


if __name__ == "__main__":
    main()
