"""The committed chain on another split of the validate stage's folds (ToolWeb only, never a
test set): how much of its margin over the constant rating is the split's.

The validate stage groups ToolWeb's tools into folds by category with one seed. Here the
stage's own candidates (clean clouds and simulated Kinect scans) are rated in the folds of
``--fold-seed`` exactly as the stage rates them (`scripts.one_sided_trials.rate_tables`: its
task functions, thresholds, checks and seeds; checks it did not run are run and kept in
``--work-dir``/checks), and Metric 1 of ``ours`` and of the training folds' constant rating is
written per kind and task, mean over folds, and pooled over the tasks per fold (ScW is left
out). Fold seed 0 is the stage's split and gives its ``ours`` and ``constant`` figures.

    python -m scripts.other_splits --fold-seed 1 --work-dir /tmp/split1 --out rows.parquet \\
        --summary reports/validation/other_split_seed1.csv
"""
import contextlib
from unittest import mock

import pandas as pd

import ptool.evaluation.validation as validation
from scripts.one_sided_trials import method_means, rate_tables, write_summary
from scripts.trial_inputs import fold_inputs, trial_parser

METHODS = ("ours", "constant")


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """`method_means` of each of `METHODS`."""
    return method_means(rows, METHODS)


def split_parser(doc: str):
    """The options of a fold trial's command (``doc`` describes it): `trial_parser`'s and
    ``--fold-seed``."""
    parser = trial_parser(doc, "folder that keeps the checks the stage did not run")
    parser.add_argument("--fold-seed", type=int, required=True, help="seed of the grouped folds")
    return parser


def rate_split(args, inputs, **replaced) -> pd.DataFrame:
    """Rate the folds of ``inputs`` as the validate stage does, with each function of
    `ptool.evaluation.validation` named in ``replaced`` (e.g. ``chain_calibration``,
    ``fit_fold_gp``) replaced where one is given, write the rows and `summary`'s table as
    ``args`` (`split_parser`'s) say, and return the rows."""
    with contextlib.ExitStack() as patches:
        for name, function in replaced.items():
            if function is not None:
                patches.enter_context(mock.patch.object(validation, name, function))
        rows = rate_tables(inputs, inputs.candidate_tables(), args.work_dir, args.tasks)
    write_summary(rows, args, summary)
    return rows


def run_split(doc: str, **replaced) -> None:
    """A fold trial's whole command: `split_parser`'s options, then `rate_split` of the folds
    of ``--fold-seed``."""
    args = split_parser(doc).parse_args()
    rate_split(args, fold_inputs(args.fold_seed), **replaced)


if __name__ == "__main__":
    run_split(__doc__)
