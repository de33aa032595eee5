"""Trials of the fold task functions (ToolWeb only, never a test set): the validate stage's
folds, candidates, checks, thresholds and seeds (`scripts.one_sided_trials.rate_tables`), with
each fold's task function fitted another way.

``--conditioned`` (stop 46): the stage's fold task function learns its hyperparameters and its
posterior from a seeded `learning.fit_size` (2000) of the fold's training rows (its clouds' own
p-tools and the augmented ones both of whose parents are among them; 3000-5600). Here it keeps
the committed fit's hyperparameters and standardisation and is then conditioned on every one
of those rows (one Cholesky factorisation, no re-optimisation).

``--two-part`` (stop 46): failures modelled apart from values. On the stage's subsample, one
task function learns the values of the rows that did not fail every run, another whether a
row did (1) or not (0); a candidate is ranked by ``clip(p, 0, 1) * value`` (a failure scores
the floor, 0). For the tasks whose p-tools often fail (rolling, cutting); use ``--tasks``.

``--floors TASK=F ...`` (stop 46): the named tasks' length-scale floors (`learning.length_scale_floor`,
in standard deviations of each input) replaced, the fold task functions fitted again with them.

The printed table is `scripts.other_splits.summary`'s: Metric 1 of ours and the constant per
kind and task, mean over folds.

    python -m scripts.task_function_trials --conditioned --fold-seed 0 --work-dir /tmp/cond0 \\
        --out rows.parquet --summary reports/validation/trials_conditioned_seed0.csv
    python -m scripts.task_function_trials --two-part --tasks rolling_dough cutting_lasagna ...
    python -m scripts.task_function_trials --floors lifting_pancake=3 rolling_dough=10 ...
"""
import dataclasses

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np

import ptool.evaluation.validation as validation
from ptool.errors import PtoolError
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.learning.gp import TaskFunction
from ptool.learning.stage import FAILED_VALUE, training_values
from scripts.other_splits import rate_split, split_parser
from scripts.trial_inputs import fold_inputs

committed_fit = validation.fit_fold_gp


def condition(gp: TaskFunction, X: np.ndarray, y: np.ndarray) -> TaskFunction:
    """``gp`` with its fitted hyperparameters and standardisation kept and its posterior
    conditioned on (n, d) ``X`` and (n,) ``y`` instead of its own training set."""
    Xs = (np.asarray(X, dtype=np.float64) - gp.x_mean_) / gp.x_scale_
    ys = (np.asarray(y, dtype=np.float64) - gp.y_mean_) / gp.y_scale_
    gp._set_training(Xs, ys, gp.theta_)
    return gp


def no_extra(extra) -> None:
    """`PtoolError` when a trial's extra rows are given: these fits replace the rows."""
    if extra is not None:
        raise PtoolError("this fit learns from the fold's own rows; it takes no extra rows")


def conditioned_fit(data, train, fit_size, seed, gp_params, extra=None):
    """`validation.fit_fold_gp`, then conditioned on every training row of the fold."""
    no_extra(extra)
    gp, _ = committed_fit(data, train, fit_size, seed, gp_params)
    every = len(data.ptools) + len(data.augmented)      # a size no fold reaches: all its rows
    rows = validation.fold_training_rows(data, train, every, seed)
    X = rows[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    return condition(gp, X, training_values(rows)), len(rows)


class TwoPartFunction:
    """A task function in two parts: ``succeeds`` (whether a p-tool's runs do not all fail,
    0 or 1) and ``value`` (its value where they do not); `predict` gives their expectation,
    a failure at `FAILED_VALUE`, and the value part's std."""

    def __init__(self, succeeds: TaskFunction, value: TaskFunction):
        self.succeeds, self.value = succeeds, value

    def predict(self, X, return_std=False):
        """(n,) expected values of (n, 21) ``X`` (and the value part's (n,) std)."""
        p = np.clip(self.succeeds.predict(X), 0.0, 1.0)
        value = self.value.predict(X, return_std)
        mean = p * (value[0] if return_std else value) + (1 - p) * FAILED_VALUE
        return (mean, value[1]) if return_std else mean


def two_part_fit(data, train, fit_size, seed, gp_params, extra=None):
    """A `TwoPartFunction` learnt from the rows `validation.fit_fold_gp` learns from."""
    no_extra(extra)
    rows = validation.fold_training_rows(data, train, fit_size, seed)
    X = rows[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    ok = rows["value"].notna().to_numpy()
    succeeds = TaskFunction(random_state=seed, **gp_params).fit(X, ok.astype(np.float64))
    value = TaskFunction(random_state=seed, **gp_params).fit(X[ok], rows["value"].to_numpy()[ok])
    return TwoPartFunction(succeeds, value), len(rows)


def floor_of(pair: str, tasks) -> tuple[str, float]:
    """(task, floor) from "task=floor", the task one of ``tasks``; `PtoolError` otherwise."""
    task, _, value = pair.partition("=")
    try:
        floor = float(value)
    except ValueError:
        floor = float("nan")
    if task in tasks and np.isfinite(floor) and floor > 0:
        return task, floor
    raise PtoolError(f"--floors takes TASK=FLOOR, a task of {sorted(tasks)} and a number > 0; "
                     f"got {pair!r}")


def with_floors(inputs, pairs: list[str]):
    """``inputs`` with the length-scale floors of ``pairs`` ("task=floor") replaced."""
    floors = dict(inputs.learning.length_scale_floor)
    floors.update(floor_of(pair, set(floors)) for pair in pairs)
    return dataclasses.replace(inputs, learning=dataclasses.replace(
        inputs.learning, length_scale_floor=floors))


def main():
    parser = split_parser(__doc__)
    fits = parser.add_mutually_exclusive_group()
    fits.add_argument("--conditioned", action="store_true",
                      help="condition each fold's task function on every training row")
    fits.add_argument("--two-part", action="store_true",
                      help="model failures apart from values (TwoPartFunction)")
    parser.add_argument("--floors", nargs="+", default=[], metavar="TASK=FLOOR",
                        help="length-scale floors to use instead of params.yaml's")
    args = parser.parse_args()
    fit = conditioned_fit if args.conditioned else two_part_fit if args.two_part else None
    rate_split(args, with_floors(fold_inputs(args.fold_seed), args.floors), fit_fold_gp=fit)


if __name__ == "__main__":
    main()
