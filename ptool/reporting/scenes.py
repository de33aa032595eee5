"""Pictures of a p-tool placed in a task world (for notebooks and reports).

The world is built exactly as a simulation run builds it (trial 0, no jitter) and rendered with
PyBullet's software renderer (``ER_TINY_RENDERER``, works in DIRECT mode), before any step.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ptool.sim import world
from ptool.sim.run import as_geometry, task_module, trial_rng
from ptool.tasks import get_task

p = world.p


def _scene_bounds(c, parts) -> tuple:
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for b, links in parts:
        for link in links:
            a, z = c.getAABB(b, link)
            if np.all(np.isfinite(a)) and np.ptp([a, z], axis=0).max() < 2.0:
                lo, hi = np.minimum(lo, a), np.maximum(hi, z)
    return lo, hi


def render_scene(ptool, task: str, width: int = 480, height: int = 360,
                 grasp_kind="superquadric", action_kind="superquadric") -> np.ndarray:
    """RGB image (height, width, 3) uint8 of the p-tool placed in ``task``'s world."""
    mod = task_module(task)
    geom = as_geometry(ptool, grasp_kind, action_kind)
    c = world.new_client(mod.DT_S, mod.SOLVER_ITERATIONS)
    try:
        _, _, scene = mod.run(c, geom, trial_rng(0, 0), jitter=0.0, visual=True)
        rig = scene["rig"]
        parts = [(rig.body, rig.tool_links)] + [(b, range(-1, c.getNumJoints(b)))
                                                 for b in scene["targets"]]
        lo, hi = _scene_bounds(c, parts)
        target = 0.5 * (lo + hi)
        dist = max(0.2, 1.5 * float(np.max(hi - lo)))
        yaw, pitch = get_task(task).view
        view = c.computeViewMatrixFromYawPitchRoll(target.tolist(), dist, yaw, pitch, 0, 2)
        proj = c.computeProjectionMatrixFOV(45, width / height, 0.01, 10)
        img = c.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                               lightDirection=[1, 1, 2], shadow=0)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))
        return rgba[:, :, :3].copy()
    finally:
        c.disconnect()


def render_scene_image(ptool, task: str, path=None, title: str | None = None, ax=None,
                       grasp_kind="superquadric", action_kind="superquadric"):
    """Draw the placed p-tool in ``task``'s world with matplotlib; save to ``path`` if given.

    Returns the matplotlib Axes.
    """
    import matplotlib.pyplot as plt

    img = render_scene(ptool, task, grasp_kind=grasp_kind, action_kind=action_kind)
    if ax is None:
        _, ax = plt.subplots(figsize=(4.8, 3.6))
    ax.imshow(img)
    ax.set_axis_off()
    ax.set_title(title or task, fontsize=9)
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        ax.figure.savefig(path, dpi=100, bbox_inches="tight")
    return ax
