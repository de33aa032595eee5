"""A trained task model on disk: ``models/<task>.npz`` (the GP) + ``models/<task>.json``.

The JSON holds the calibrated thresholds that turn a value into a rating 1-4, the task score's
range (a predicted value is clipped to it), how many of the candidates the task function ranks
highest are simulated (`ptool.assessment.choice`; 0: the task function's value rates, the
paper's rule) and over how many runs the one chosen is valued (1 where a file lacks it: those
before it ran trial 0 alone), and the task's ideal p-tool (the training p-tool with the highest simulated value), with its part kinds.
Neither file can run code when loaded.
"""
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ptool.errors import PtoolError
from ptool.io import atomic_write
from ptool.learning.calibration import ratings_from_thresholds
from ptool.learning.gp import TaskFunction

NEWER_KEYS = ("score_range", "check_candidates")  # a file from before a key lacks it


@dataclass(frozen=True, eq=False)
class TaskModel:
    """Everything needed to rate p-tools for one task."""

    task: str
    gp: TaskFunction
    thresholds: tuple[float, float, float]
    ideal_vector: np.ndarray            # (21,)
    ideal_kinds: tuple[str, str]        # (grasp kind, action kind)
    score_range: tuple[float, float]    # (floor, ceiling) of the task's score, its units
    check_candidates: int               # best-ranked candidates simulated (0: none)
    check_trials: int = 1               # runs the chosen candidate's value is the mean of

    def predict(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Predicted values, their standard deviations and ratings for p-tools X (m, 21)."""
        value, std = self.gp.predict(X, return_std=True)
        return value, std, ratings_from_thresholds(value, self.thresholds)

    def save(self, folder: str | Path) -> None:
        """Write ``<folder>/<task>.npz`` and ``<folder>/<task>.json``."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        self.gp.save(folder / f"{self.task}.npz")
        meta = {"task": self.task, "thresholds": [float(t) for t in self.thresholds],
                "ideal_vector": [float(v) for v in self.ideal_vector],
                "ideal_kinds": list(self.ideal_kinds),
                "score_range": [float(v) for v in self.score_range],
                "check_candidates": int(self.check_candidates),
                "check_trials": int(self.check_trials)}
        with atomic_write(folder / f"{self.task}.json") as tmp:
            tmp.write_text(json.dumps(meta, indent=1) + "\n")


def load_task_model(task: str, folder: str | Path) -> TaskModel:
    """Read the model pair of ``task`` from ``folder``; `PtoolError` names the file and the
    problem."""
    folder = Path(folder)
    meta_path = folder / f"{task}.json"
    if not meta_path.is_file():
        raise PtoolError(f"{meta_path}: no model for task '{task}'; run the pipeline "
                         "(make repro) or pass the models folder")
    try:
        meta = json.loads(meta_path.read_text())
        absent = [k for k in NEWER_KEYS if isinstance(meta, dict) and k not in meta]
        if not absent:
            thresholds = tuple(float(t) for t in meta["thresholds"])
            ideal = np.asarray(meta["ideal_vector"], dtype=np.float64)
            kinds = tuple(str(k) for k in meta["ideal_kinds"])
            value_range = tuple(float(v) for v in meta["score_range"])
            checked = meta["check_candidates"]
            trials = meta.get("check_trials", 1)
    except (KeyError, ValueError, TypeError) as exc:
        raise PtoolError(f"{meta_path}: corrupted model file ({exc}); re-run the learning "
                         "stage") from exc
    if absent:
        raise PtoolError(f"{meta_path}: no {absent[0].replace('_', ' ')} (a model file from "
                         f"before they held one); re-run the learning stage (dvc repro "
                         f"learning@{task})")
    if len(thresholds) != 3 or not np.all(np.diff(thresholds) >= 0) or ideal.shape != (21,) \
            or len(kinds) != 2 or len(value_range) != 2 or not value_range[0] < value_range[1] \
            or not isinstance(checked, int) or checked < 0 \
            or not isinstance(trials, int) or trials < 1:
        raise PtoolError(f"{meta_path}: corrupted model file (thresholds, ideal p-tool, "
                         "kinds, score range, checked candidates or check trials malformed); "
                         "re-run the learning stage")
    gp = TaskFunction.load(folder / f"{task}.npz")
    if gp.n_features_in_ != 21:
        raise PtoolError(f"{folder / f'{task}.npz'}: expects {gp.n_features_in_} inputs, not 21")
    return TaskModel(task, gp, thresholds, ideal, kinds, value_range, checked, trials)
