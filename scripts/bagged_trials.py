"""Trial (stop 47): the chain's thresholds bagged over bootstrap resamples of the training
tools, in place of one search over them (ToolWeb only, never a test set).

Each fold's chain thresholds are the triple that maximises Metric 1 over the training tools'
chain values (`ptool.learning.stage.chain_calibration`): an in-sample optimum over the few
tools rated 3 or 4, which one tool more or less can move. Here the same search runs on
``BOOTSTRAPS`` resamples of the training tools (drawn with replacement, seeded), and a value is
rated the integer nearest the mean of its resamples' ratings (halves up), the rating of least
expected squared error under the bootstrap. That rule is itself a threshold triple: with
``C(v)`` the number of the ``3 B`` resampled thresholds at or below v, the mean rating is
``1 + C(v) / B``, so it reaches r + 1/2 at the ``ceil((r - 1/2) B)``-th smallest of them (r =
1, 2, 3). Everything else is the validate stage's (`scripts.other_splits.run_split`).

    python -m scripts.bagged_trials --fold-seed 0 --work-dir /tmp/bag0 --out rows.parquet \\
        --summary reports/validation/trials_bagged_seed0.csv
"""
import math

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np

from ptool.learning.calibration import calibrate_thresholds
from scripts.other_splits import run_split
from scripts.trial_inputs import calibration_with

BOOTSTRAPS = 100
SEED = 0


def bagged_thresholds(values: np.ndarray, ratings: np.ndarray, steps: int,
                      bootstraps: int = BOOTSTRAPS, seed: int = SEED) -> tuple[float, float, float]:
    """Thresholds (a, b, c) that rate a value the rounded mean (halves up) of its ratings by
    the searched thresholds of ``bootstraps`` resamples of the (n,) training ``values`` and
    their ``ratings`` (1-4)."""
    rng = np.random.default_rng(seed)   # folds with as many training tools draw the same picks
    pooled = []
    for _ in range(bootstraps):
        pick = rng.integers(0, len(values), len(values))
        pooled += calibrate_thresholds([[v] for v in values[pick]], ratings[pick],
                                       steps=steps).thresholds
    pooled = np.sort(pooled)
    return tuple(float(pooled[math.ceil((r - 0.5) * bootstraps) - 1]) for r in (1, 2, 3))


if __name__ == "__main__":
    run_split(__doc__, chain_calibration=calibration_with(bagged_thresholds))
