"""Cutting lasagne.

Authors' Gazebo world: a 10 x 10 grid of 1 cm spheres (10 g) in two layers joined by vertical
prismatic joints; the tool moves along x at 0.5 m/s, 0.25 m/s after contact.  Score =
(1 - median displacement of the spheres that moved at least 1 mm) x (1 - fraction of spheres
displaced at least 5 cm).

PyBullet translation and departures:

- Each of the 100 columns (a bottom and a top sphere, 1 cm diameter, 10 g each) is ONE rigid
  body, a capsule of radius 5 mm and height 2 cm: the two layers move together (the authors'
  vertical joint between them never matters when the tool moves horizontally) and one body per
  column halves the bodies.  Displacements are measured per column (in x-y) and counted for
  both of its spheres.
- The cutting world has NO gravity and the columns do not touch the table: the dish's
  resistance is linear and angular damping 0.9 instead of friction with the table.  The tool is
  held at a fixed height by its rig, so gravity changes nothing else.  Reason: 100 resting
  contacts with the table made a step cost ~1 ms more, and columns standing on a rounded end
  (spheres, capsules) tip over on their own.
- Columns stand on a 12 mm pitch (2 mm gaps) instead of touching: closer than that, PyBullet's
  contact margin makes neighbours push each other apart at rest (every column "moved" 1 mm
  before the tool arrived).
- Placement by the cutting task frame (action axis along y, grasp -> action down): the lowest
  point of the action part 1 mm above the table top, its front 5 mm before the grid, centred on
  the grid's middle line (y = 0, between two rows of columns).
- Motion: prismatic x at 0.5 m/s, 0.25 m/s once it has touched the lasagne (force limit 100 N),
  until the action part has left the grid's far side.
- Time step 1/120 s, 10 solver iterations.  Failure: the tool never touched the lasagne ("no
  contact"); no progress for 0.3 s ("stuck").
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from .placement import jitter_rotation, task_rotation
from .tool_body import ToolGeometry
from .world import TABLE_TOP_Z, StallWatch, build_rig, check_finite, table

TASK = "cutting_lasagna"
DT_S = 1 / 120
SOLVER_ITERATIONS = 10
N_GRID = 10
SPHERE_R = 0.005
PITCH_M = 0.012   # 2 mm gaps: closer columns repel through PyBullet's contact margin
SPHERE_MASS_KG = 0.01
COLUMN_FRICTION = 0.3
COLUMN_DAMPING = 0.9
SPEED_FREE, SPEED_CUT = 0.5, 0.25
GROUP_TOOL, GROUP_FOOD, GROUP_TABLE = 1, 2, 4
SCORE_RANGE = (0.0, 1.0)  # the authors' cutting score


def build_lasagne(c):
    """100 two-layer columns; returns (bodies, initial xy (100, 2))."""
    col = c.createCollisionShape(p.GEOM_CAPSULE, radius=SPHERE_R, height=2 * SPHERE_R)
    half = N_GRID * PITCH_M / 2
    xs = -half + PITCH_M * (np.arange(N_GRID) + 0.5)
    bodies, xy = [], []
    for i in range(N_GRID):
        for j in range(N_GRID):
            b = c.createMultiBody(2 * SPHERE_MASS_KG, col,
                                  basePosition=[xs[i], xs[j], TABLE_TOP_Z + 2 * SPHERE_R + 1e-4],
                                  useMaximalCoordinates=True)
            c.changeDynamics(b, -1, lateralFriction=COLUMN_FRICTION, linearDamping=COLUMN_DAMPING,
                             angularDamping=COLUMN_DAMPING)
            c.setCollisionFilterGroupMask(b, -1, GROUP_FOOD, GROUP_TOOL | GROUP_FOOD)
            bodies.append(b)
            xy.append((xs[i], xs[j]))
    return bodies, np.array(xy)


def displacements(c, bodies, xy0) -> np.ndarray:
    pos = np.array([c.getBasePositionAndOrientation(b)[0] for b in bodies])
    check_finite(pos)
    return np.linalg.norm(pos[:, :2] - xy0, axis=1)


def lasagne_score(d: np.ndarray) -> float:
    """The authors' cutting score from per-sphere displacements (m)."""
    moved = d[d >= 0.001]
    med = float(np.median(moved)) if moved.size else 0.0
    return (1.0 - med) * (1.0 - float(np.mean(d >= 0.05)))


def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    rot = jitter_rotation(rng, 2.0 * jitter) @ task_rotation(geom, TASK)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"]) @ rot.T
    half = N_GRID * PITCH_M / 2
    start_x = -half - 0.005
    offset = np.array([start_x - act[:, 0].max(),
                       -0.5 * (act[:, 1].max() + act[:, 1].min()) + rng.uniform(-1, 1) * 0.001 * jitter,
                       TABLE_TOP_Z + 0.001 - act[:, 2].min()])
    c.setGravity(0, 0, 0)  # see the module docstring: no gravity, no dish contacts
    bodies, xy0 = build_lasagne(c)
    tbl = table(c)
    c.setCollisionFilterGroupMask(tbl, -1, GROUP_TABLE, GROUP_TOOL)
    rig = build_rig(c, geom, rot, offset, [(p.JOINT_PRISMATIC, (1, 0, 0), offset)], visual=visual)
    # the tool's links keep PyBullet's default group 1 (= GROUP_TOOL) and mask (all): group
    # masks set on multibody links have no effect in PyBullet 3.2.7, on rigid bodies they do
    scene = {"rig": rig, "targets": bodies}
    if visual:
        return np.nan, "", scene
    food = set(bodies)
    travel = 2 * half + 0.01 + float(np.ptp(act[:, 0]))
    touched = False
    watch = StallWatch(SPEED_CUT, DT_S, 0.0)
    max_steps = int(3 * travel / SPEED_CUT / DT_S) + 1
    for step in range(max_steps):
        v = SPEED_CUT if touched else SPEED_FREE
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=v, force=100)
        c.stepSimulation()
        if not touched:
            touched = any(cp[2] in food for cp in c.getContactPoints(bodyA=rig.body))
        x = c.getJointState(rig.body, 0)[0]
        if x >= travel:
            break
        if watch.stuck(x):
            return np.nan, "stuck", scene
    else:
        return np.nan, "timeout", scene
    if not touched:
        return np.nan, "no contact", scene
    d = displacements(c, bodies, xy0)
    return lasagne_score(np.repeat(d, 2)), "", scene
