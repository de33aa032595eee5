"""Place any p-tool in a task world by one generic rule per task.

Task frames (`ptool.tasks.Task`'s ``faces`` and ``direction``, from docs/REFERENCE.md): for each
task, the direction the action part faces and the direction from the grasp centre to the action
centre, in the world.  We read "the direction the
action part faces" as the action part's own +z axis (its long axis; for a superparaboloid bowl,
the direction its opening faces).  The p-tool (canonical frame) is rotated so that its grasp ->
action direction maps exactly onto the task's, and its action axis as close as possible onto the
task's facing direction (``Rotation.align_vectors`` with the first pair as primary).  Each world
then translates the rotated tool from the extents of its vertices (``support``), so no p-tool is
placed by hand.  Per-trial jitter is a small random rotation and translation.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ptool.tasks import get_task

from .tool_body import ToolGeometry


def _frame(task: str) -> tuple[np.ndarray, np.ndarray]:
    """The task's (faces, direction) unit vectors (3,) in the world."""
    frame = get_task(task)
    return np.asarray(frame.faces, float), np.asarray(frame.direction, float)


def task_rotation(geom: ToolGeometry, task: str, bowl_by_opening: bool = False) -> np.ndarray:
    """Rotation (3, 3) from the p-tool's canonical frame to the task's world frame.

    ``bowl_by_opening``: a one-part bowl (grasp = action superparaboloid, zero grasp -> action
    vector) is held by its rim with its opening as the task faces (scooping: to receive the
    grains), instead of along its axis as any one-part tool."""
    faces, direction = _frame(task)
    c = geom.action_center
    f = geom.action_axis
    if bowl_by_opening and np.linalg.norm(c) < 1e-6 and geom.action.kind == "superparaboloid":
        rot, _ = Rotation.align_vectors([faces], [f])
        return rot.as_matrix()
    # a one-part stick or blade is held along its long axis (the grasp part's z)
    d = c / np.linalg.norm(c) if np.linalg.norm(c) > 1e-6 else np.array([0.0, 0.0, 1.0])
    if abs(float(np.dot(f, d))) > 0.999:  # degenerate secondary: align the primary only
        rot, _ = Rotation.align_vectors([direction], [d])
    else:
        rot, _ = Rotation.align_vectors([direction, faces], [d, f], weights=[np.inf, 1.0])
    return rot.as_matrix()


def action_axis_by_size(geom: ToolGeometry, largest: bool) -> np.ndarray:
    """Unit axis (3,) of the action part's largest (or smallest) half-extent, canonical frame."""
    scale = np.asarray(geom.action.scale, float)
    k = int(np.argmax(scale) if largest else np.argmin(scale))
    return np.asarray(geom.action.rotation, float)[:, k]


def size_axis_rotation(geom: ToolGeometry, task: str, largest: bool) -> np.ndarray:
    """Rotation (3, 3) that lays the action part's longest (a roller's axis) or thinnest (a
    blade's normal) axis exactly on the task's facing direction, and the grasp -> action
    direction as close as possible onto the task's."""
    faces, direction = _frame(task)
    f = action_axis_by_size(geom, largest)
    c = geom.action_center
    if np.linalg.norm(c) < 1e-6 or abs(float(np.dot(f, c / np.linalg.norm(c)))) > 0.999:
        rot, _ = Rotation.align_vectors([faces], [f])  # grasp on that axis: any turn about it
    else:
        rot, _ = Rotation.align_vectors([faces, direction], [f, c / np.linalg.norm(c)],
                                        weights=[np.inf, 1.0])
    return rot.as_matrix()


PLACEMENTS = ("frame", "longest_axis", "thinnest_axis", "bowl_by_opening")


def placement(geom, task: str) -> np.ndarray:
    """Rotation (3, 3) from the canonical frame of ``geom`` (a `ToolGeometry` or a `PTool`) to
    ``task``'s world by the task's placement rule (`ptool.tasks.Task.placement`): the one
    orientation both the task's world and an assessment's pose use."""
    rule = get_task(task).placement
    if rule == "longest_axis":
        return size_axis_rotation(geom, task, largest=True)
    if rule == "thinnest_axis":
        return size_axis_rotation(geom, task, largest=False)
    return task_rotation(geom, task, bowl_by_opening=rule == "bowl_by_opening")


def jitter_rotation(rng: np.random.Generator, deg: float) -> np.ndarray:
    """A small random rotation, at most ``deg`` degrees about a random axis."""
    if deg <= 0:
        return np.eye(3)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return Rotation.from_rotvec(axis * np.deg2rad(rng.uniform(-deg, deg))).as_matrix()


def support(points: np.ndarray, direction) -> float:
    """Largest extent of ``points`` (n, 3) along ``direction``."""
    return float(np.max(points @ np.asarray(direction, float)))
