"""The tasks a tool is assessed for: one registry entry holds everything a task is.

Each `Task` names its world module (``ptool/sim/<world>.py``), its task frame (REFERENCE's
"task frames": the direction the action part faces and the direction from grasp centre to
action centre, in the world) and the rule that orients a p-tool by it, the camera view of its
pictures, the authors' calibrated
thresholds (in their Gazebo worlds' units) and the paper's Table II figures. A task name is
checked once, where it enters (`get_task`); everything after it takes the `Task` or its name.
Adding a task is adding one entry here and one world module (README, "Adding a task").
"""
from dataclasses import dataclass

import numpy as np

from ptool.errors import PtoolError


@dataclass(frozen=True)
class PaperFigures:
    """The paper's Table II row of a task: Metric 1 of its method, of ScW and of random
    ratings (mean, std and the value only 5 % of draws exceed) on ToolArtec."""

    ours: float
    scw: float
    random: float
    random_std: float
    random_p05: float


@dataclass(frozen=True)
class Task:
    """One task.

    Attributes
    ----------
    name : str, e.g. "hammering_nail"
    world : str, the module of its PyBullet world (a ``run(client, geometry, rng, jitter)``)
    faces : (3,) unit vector, world direction the action part faces (its local +z)
    direction : (3,) unit vector, world direction from grasp centre to action centre
    view : (yaw, pitch) of the camera in its scene pictures, degrees
    placement : how a p-tool is oriented in the world (`ptool.sim.placement.PLACEMENTS`):
        "frame" (grasp -> action on ``direction``, the action axis towards ``faces``),
        "longest_axis" (a roller's axis on ``faces``), "thinnest_axis" (a blade's normal on
        ``faces``) or "bowl_by_opening" ("frame", but a one-part bowl opens towards ``faces``)
    authors_thresholds : the authors' three thresholds, or None (scooping: not published)
    paper : its Table II figures, or None when the paper does not evaluate it
    """

    name: str
    world: str
    faces: tuple
    direction: tuple
    view: tuple
    placement: str
    authors_thresholds: tuple | None = None
    paper: PaperFigures | None = None

    @property
    def in_paper(self) -> bool:
        """Whether the paper's tables cover this task (its "paper four")."""
        return self.paper is not None


_DIAGONAL_DOWN = (1 / np.sqrt(2), 0.0, -1 / np.sqrt(2))
REGISTRY = {t.name: t for t in (
    Task("hammering_nail", "ptool.sim.hammering", (1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0, -15),
         "frame", (0.003, 0.004, 0.0044), PaperFigures(0.94, 0.79, 0.77, 0.03, 0.82)),
    Task("lifting_pancake", "ptool.sim.lifting", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (-60, -30),
         "frame", (0.565, 2.0, 2.647), PaperFigures(0.87, 0.87, 0.73, 0.05, 0.81)),
    Task("rolling_dough", "ptool.sim.rolling", (0.0, 1.0, 0.0), _DIAGONAL_DOWN, (-40, -35),
         "longest_axis", (5.275, 6.822, 8.113), PaperFigures(0.91, 0.86, 0.66, 0.04, 0.72)),
    Task("cutting_lasagna", "ptool.sim.cutting", (0.0, 1.0, 0.0), (0.0, 0.0, -1.0), (-50, -35),
         "thinnest_axis", (0.7933, 0.8306, 0.8911), PaperFigures(0.81, 0.83, 0.70, 0.05, 0.78)),
    Task("scooping_grains", "ptool.sim.scooping", (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (-40, -40),
         "bowl_by_opening"),
)}
TASKS = tuple(REGISTRY)
PAPER_TASKS = tuple(name for name, t in REGISTRY.items() if t.in_paper)


def get_task(name: str) -> Task:
    """The registry entry of ``name``, or `PtoolError` naming the known tasks."""
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise PtoolError(f"unknown task '{name}'; choose one of {', '.join(TASKS)}") from None


def check_task(name: str) -> str:
    """``name`` itself when it is a known task, else `PtoolError` (see `get_task`)."""
    return get_task(name).name
