"""Learning a task function (paper, Section IV): from simulated p-tools to ratings.

`calibration` (Metric 1, thresholds from hand labels, chance baselines), `augment`
(interpolated p-tools), `balance` (a training set balanced over ratings 1-4), `gp` (the exact
Gaussian process with an ARD squared-exponential kernel, `TaskFunction`), `stage` (the steps
of the learning stage) and `model_files` (a trained task model on disk). Uses `ptool.sim` to
simulate the training p-tools.
"""
