"""Trial: fold task functions conditioned on every training row (ToolWeb only, never a test set).

The validate stage's fold task function learns its hyperparameters and its posterior from a
seeded `learning.fit_size` (2000) of the fold's training rows (its clouds' own p-tools and the
augmented ones both of whose parents are among them; about 7700), so most of ToolWeb's
simulated p-tools never reach it. Here each fold's task function keeps the committed fit's
hyperparameters and standardisation and is then conditioned on every one of those rows (one
Cholesky factorisation, no re-optimisation); everything else is the stage's (candidates,
checks, thresholds, seeds: `scripts.one_sided_trials.rate_tables`). The printed table is
`scripts.other_splits.summary`'s: Metric 1 of ours and the constant per kind and task.

    python -m scripts.conditioned_trials --fold-seed 0 --work-dir /tmp/cond0 --out rows.parquet \\
        --summary reports/validation/trials_conditioned_seed0.csv
"""
from contextlib import contextmanager

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np

import ptool.evaluation.validation as validation
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.learning.gp import TaskFunction
from ptool.learning.stage import training_rows, training_values
from scripts.one_sided_trials import rate_tables, write_summary
from scripts.other_splits import summary
from scripts.trial_inputs import fold_inputs, trial_parser

committed_fit = validation.fit_fold_gp


def condition(gp: TaskFunction, X: np.ndarray, y: np.ndarray) -> TaskFunction:
    """``gp`` with its fitted hyperparameters and standardisation kept and its posterior
    conditioned on (n, d) ``X`` and (n,) ``y`` instead of its own training set."""
    Xs = (np.asarray(X, dtype=np.float64) - gp.x_mean_) / gp.x_scale_
    ys = (np.asarray(y, dtype=np.float64) - gp.y_mean_) / gp.y_scale_
    gp._set_training(Xs, ys, gp.theta_)
    return gp


def conditioned_fit(data, train, fit_size, seed, gp_params, extra=None):
    """`validation.fit_fold_gp`, then conditioned on every training row of the fold."""
    gp, _ = committed_fit(data, train, fit_size, seed, gp_params, extra)
    own = data.ptools[data.ptools.cloud.isin(train)]
    aug = data.augmented[data.augmented.cloud_a.isin(train) & data.augmented.cloud_b.isin(train)]
    rows = training_rows(own, aug, len(own) + len(aug), seed)
    X = rows[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    return condition(gp, X, training_values(rows)), len(rows)


@contextmanager
def conditioned_folds():
    """The validate stage's folds with `conditioned_fit` as their task functions' fit."""
    validation.fit_fold_gp = conditioned_fit
    try:
        yield
    finally:
        validation.fit_fold_gp = committed_fit


def main():
    parser = trial_parser(__doc__, "folder that keeps the checks the stage did not run")
    parser.add_argument("--fold-seed", type=int, required=True, help="seed of the grouped folds")
    args = parser.parse_args()
    inputs = fold_inputs(args.fold_seed)
    with conditioned_folds():
        rows = rate_tables(inputs, inputs.candidate_tables(), args.work_dir, args.tasks)
    write_summary(rows, args, summary)


if __name__ == "__main__":
    main()
