"""Trial (stop 46): the chain's ratings by the least expected squared error under an ordinal
model, in place of its searched thresholds (ToolWeb only, never a test set).

Each fold's chain thresholds are the triple that maximises Metric 1 over the training tools'
chain values (`ptool.learning.stage.chain_calibration`), an in-sample optimum over the few
tools rated 3 or 4. Here a cumulative-logit model is fitted to the same values and labels,
``P(r <= j | v) = sigmoid(theta_j - beta z)`` (j = 1..3, z the standardised value, a small
L2 penalty), and a value is rated ``round(E[r | v])``, the rating whose expected squared error
(so expected Metric 1) is best: the thresholds are where ``E[r | v]`` crosses 1.5, 2.5 and
3.5. When beta is not positive, or the model rates the training tools worse than their best
constant rating, the constant rates. Everything else is the validate stage's
(`scripts.one_sided_trials.rate_tables`); the table is `scripts.other_splits.summary`'s.

    python -m scripts.ordinal_trials --fold-seed 0 --work-dir /tmp/ord0 --out rows.parquet \\
        --summary reports/validation/trials_ordinal_seed0.csv
"""
import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np
from scipy.optimize import brentq, minimize
from scipy.special import expit

from ptool.learning.calibration import metric1, ratings_from_thresholds
from scripts.other_splits import run_split
from scripts.trial_inputs import calibration_with

PENALTY = 0.01      # L2 on beta and theta_1: finite when the values separate the labels
Z_RANGE = 50.0      # standardised values searched for the thresholds
BEYOND = 1e300      # a threshold no value reaches (thresholds must be finite)


def cumulative(params: np.ndarray, z: np.ndarray) -> np.ndarray:
    """P(r <= j | z) (n, 3), j = 1..3, under the cumulative-logit ``params`` (beta, theta_1,
    log gaps theta_2 - theta_1 and theta_3 - theta_2) for (n,) standardised values ``z``."""
    thetas = np.cumsum([params[1], np.exp(params[2]), np.exp(params[3])])
    return expit(thetas[None, :] - params[0] * np.asarray(z)[:, None])


def expected_rating(params: np.ndarray, z: np.ndarray) -> np.ndarray:
    """E[r | z] (n,) under the cumulative-logit ``params`` (`cumulative`)."""
    return 1 + np.sum(1 - cumulative(params, z), axis=1)


def fit_ordinal(z: np.ndarray, ratings: np.ndarray) -> np.ndarray:
    """Penalised maximum-likelihood cumulative-logit ``params`` for (n,) ``z`` and ratings 1-4."""
    def loss(params):
        below = np.concatenate([np.zeros((len(z), 1)), cumulative(params, z),
                                np.ones((len(z), 1))], axis=1)
        p = below[np.arange(len(z)), ratings] - below[np.arange(len(z)), ratings - 1]
        return -np.sum(np.log(np.maximum(p, 1e-12))) + PENALTY * np.sum(params[:2] ** 2)
    return minimize(loss, np.array([1.0, -1.0, 0.0, 0.0]), method="Nelder-Mead",
                    options={"maxiter": 4000, "xatol": 1e-6, "fatol": 1e-9}).x


def ordinal_thresholds(values: np.ndarray, ratings: np.ndarray) -> tuple[float, float, float]:
    """Thresholds (a, b, c) that rate a value ``round(E[r | v])`` under the model fitted to the
    training tools' (n,) ``values`` and ``ratings``; the best constant's when the model has no
    positive slope or rates them worse than it."""
    mean, scale = values.mean(), values.std() or 1.0
    params = fit_ordinal((values - mean) / scale, ratings)
    constant = max(range(1, 5), key=lambda k: (metric1(np.full(len(ratings), k), ratings), -k))
    fixed = tuple(-BEYOND if j < constant else BEYOND for j in (1, 2, 3))
    if params[0] <= 0:
        return fixed
    def crossing(level):
        f = lambda z: expected_rating(params, [z])[0] - level
        if f(-Z_RANGE) >= 0:
            return -BEYOND
        if f(Z_RANGE) < 0:
            return BEYOND
        return mean + scale * brentq(f, -Z_RANGE, Z_RANGE)
    thresholds = tuple(crossing(level) for level in (1.5, 2.5, 3.5))
    if metric1(ratings_from_thresholds(values, thresholds), ratings) < \
            metric1(np.full(len(ratings), constant), ratings):
        return fixed
    return thresholds


if __name__ == "__main__":
    run_split(__doc__, chain_calibration=calibration_with(
        lambda values, ratings, steps: ordinal_thresholds(values, ratings)))
