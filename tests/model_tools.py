"""Small task models for the command-line tests (fast to fit, no pipeline run needed)."""
from pathlib import Path

import numpy as np

from ptool.geometry.ptool import VECTOR_LOWER, VECTOR_UPPER
from ptool.learning.gp import TaskFunction
from ptool.learning.model_files import TaskModel
from ptool.learning.stage import score_range
from ptool.tasks import TASKS


def small_models(folder: Path, n: int) -> Path:
    """``folder`` holding a model for every task: a GP on ``n`` random p-tools (value = their
    grasp_a3_m, fixed hyperparameters), thresholds 0.1 / 0.2 / 0.3."""
    X = np.random.default_rng(0).uniform(VECTOR_LOWER, VECTOR_UPPER, (n, 21))
    gp = TaskFunction(optimize=False).fit(X, X[:, 2])
    for task in TASKS:
        model = TaskModel(task, gp, (0.1, 0.2, 0.3), X[0], ("superquadric",) * 2,
                          score_range(task), 0)
        model.save(folder)
    return folder
