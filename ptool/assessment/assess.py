"""Assess a new tool for a task: its rating, and where and how a robot should hold it.

Pipeline (paper, Section V): every candidate p-tool of the cloud (`ptool.assessment.candidates`)
is scored by the task function and the best kept. Its part segments give the points to grasp
and the points that act; its cloud -> p-tool transform and the task frame give the pose. Our
addition: the candidates the task function ranks highest (the model file's
``check_candidates``; 0 for the paper's rule) are simulated in the task's world, and the tool
is held as the one that does best and rated by its mean over the model file's ``check_trials``
runs (`ptool.assessment.choice`).
"""
import warnings
from concurrent.futures import Executor
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ptool.assessment.candidates import Candidates, candidates
from ptool.assessment.choice import check_pool, checked_choice
from ptool.errors import PtoolError
from ptool.geometry.extraction import cloud_to_ptool
from ptool.geometry.ptool import VECTOR_NAMES, PTool
from ptool.learning.calibration import ratings_from_thresholds
from ptool.learning.model_files import TaskModel, load_task_model
from ptool.paths import default_models_dir
from ptool.sim.placement import placement
from ptool.tasks import TASKS, check_task

@dataclass(frozen=True, eq=False)
class Assessment:
    """The chosen p-tool of a cloud for one task, and the grasp pose it implies.

    Attributes
    ----------
    task : str
    rating : int, 1-4
    value : float, the value rated: the chosen p-tool's simulated value (task units), or
        ``predicted`` where it was not simulated (``check`` says why)
    predicted, std : float, the task function's value of the chosen p-tool (clipped to the
        task score's range) and its predictive std (task units)
    check : str, "" when ``value`` is simulated, else the reason it is not
    ptool : PTool, the chosen p-tool (canonical frame)
    grasp_indices, action_indices : (k,) int, indices into the input points
    grasp_center, grasp_axis, action_center, action_direction : (3,) input-cloud coordinates
        (metres; unit axes): where to hold, along which axis, where the action part is and
        which way it faces
    quaternion : (4,) x, y, z, w: the rotation taking input-cloud coordinates to the task frame
        so that the tool is oriented as the task expects
    candidates : int, p-tools scored
    notes : tuple of str, conversions and fallbacks applied to the input
    """

    task: str
    rating: int
    value: float
    predicted: float
    std: float
    check: str
    ptool: PTool
    grasp_indices: np.ndarray
    action_indices: np.ndarray
    grasp_center: np.ndarray
    grasp_axis: np.ndarray
    action_center: np.ndarray
    action_direction: np.ndarray
    quaternion: np.ndarray
    candidates: int
    notes: tuple = field(default=())

    def part_labels(self, n: int) -> np.ndarray:
        """(n,) uint8 label of each of the n input points: 0 unused, 1 grasp, 2 action."""
        labels = np.zeros(n, dtype=np.uint8)
        labels[self.grasp_indices], labels[self.action_indices] = 1, 2
        return labels

    def to_dict(self) -> dict:
        """Every field as JSON-ready numbers and lists (SI units)."""
        return {"task": self.task, "rating": int(self.rating), "value": float(self.value),
                "predicted": float(self.predicted), "std": float(self.std),
                "check": self.check, "ptool": [float(v) for v in self.ptool.to_vector()],
                "ptool_kinds": [self.ptool.grasp.kind, self.ptool.action.kind],
                "grasp_indices": self.grasp_indices.tolist(),
                "action_indices": self.action_indices.tolist(),
                "grasp_center_m": self.grasp_center.tolist(),
                "grasp_axis": self.grasp_axis.tolist(),
                "action_center_m": self.action_center.tolist(),
                "action_direction": self.action_direction.tolist(),
                "quaternion_xyzw": self.quaternion.tolist(), "candidates": self.candidates,
                "notes": list(self.notes)}


def choose(cands: Candidates, model: TaskModel, seed: int = 0,
           pool: Executor | None = None) -> Assessment:
    """The candidate p-tool ``model``'s task is rated by, its rating and its grasp pose: of the
    ``model.check_candidates`` candidates the task function ranks highest, the one that does
    best in simulation, valued over ``model.check_trials`` runs (`ptool.assessment.choice`;
    runs seeded from ``seed``, in ``pool``, a `check_pool`; None: this process)."""
    X = cands.table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    mean = model.gp.predict(X)                 # the std of the chosen p-tool only, below
    order = np.argsort(-mean, kind="stable")
    predicted = np.clip(mean[order], *model.score_range)
    first, checked = checked_choice(cands.table.iloc[order], predicted, model.task,
                                    model.check_candidates, model.score_range[0], seed, pool,
                                    model.check_trials)
    best = int(order[first])
    _, std = model.gp.predict(X[best:best + 1], return_std=True)
    rating = ratings_from_thresholds([checked.value], model.thresholds)
    row = cands.table.iloc[best]
    ptool = cands.ptools[best]
    labels = cands.labelings[int(row.labeling)]
    to_ptool = cloud_to_ptool(row)
    rotation, offset = to_ptool[:3, :3], to_ptool[:3, 3]
    back = rotation.T                                  # p-tool frame -> cloud frame
    to_task = placement(ptool, model.task) @ rotation
    return Assessment(
        task=model.task, rating=int(rating[0]), value=checked.value,
        predicted=float(predicted[first]),
        std=float(std[0]), check=checked.reason, ptool=ptool,
        grasp_indices=np.flatnonzero(labels == row.grasp_segment),
        action_indices=np.flatnonzero(labels == row.action_segment),
        grasp_center=back @ (np.zeros(3) - offset), grasp_axis=back[:, 2],
        action_center=back @ (ptool.action.center - offset),
        action_direction=back @ ptool.action_axis,
        quaternion=Rotation.from_matrix(to_task).as_quat(), candidates=len(X),
        notes=cands.notes)


def assess(cloud_or_points, mass_kg: float, task: str, segments=None, seed: int = 0,
           models=None, workers: int = 1):
    """Rate a tool for ``task`` (or every task with ``task="all"``) and give its grasp pose.

    Parameters
    ----------
    cloud_or_points : `Cloud` or (n, 3) points, metres (millimetres are detected)
    mass_kg : float, the tool's mass
    task : one of `TASKS`, or "all"
    segments : (n,) int segment ids, optional (default: the cloud's own, else automatic)
    models : folder of the task models, or a dict task -> `TaskModel` (default ``models/``)
    workers : int, processes the segments are fitted and the candidates simulated in (1: this
        process; the result does not depend on it)

    Returns
    -------
    Assessment, or a dict task -> Assessment for ``task="all"``
    """
    tasks = TASKS if task == "all" else (check_task(task),)
    if isinstance(models, dict) and not set(tasks) <= set(models):
        raise PtoolError(f"models has no entry for task(s) {sorted(set(tasks) - set(models))}")
    folder = default_models_dir() if models is None else models
    loaded = {t: folder[t] if isinstance(folder, dict) else load_task_model(t, folder)
              for t in tasks}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        cands = candidates(cloud_or_points, mass_kg, segments, seed, workers=workers)
    checks = any(loaded[t].check_candidates for t in tasks)
    with check_pool(workers if checks else 1) as pool:      # one pool for every task's checks
        result = {t: choose(cands, loaded[t], seed, pool) for t in tasks}
    return result if task == "all" else result[task]
