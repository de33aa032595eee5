"""Scooping grains.

Authors' Gazebo world: 5 x 7 x 5 small spheres (radius 14.5 mm, 0.1 g) in a box; the tool
scoops and lifts; the score is the number of grains resting at least 1.5 cm above the bottom of
the action part once lifted.

PyBullet translation and departures:

- 70 grains (5 x 7 x 2 instead of the authors' 5 x 7 x 5), radius 14.5 mm, 1 g each (0.1 g
  against a tool of up to 1 kg makes the contact solver jitter), friction 0.5, in a box that
  just holds the authors' 5 x 7 footprint (inside 15.5 x 21.3 cm, 8 cm walls).  The count is the
  authors' count; the best possible score is 70 instead of 175.
- The "scoop" is done the cheap way: the tool's action part starts at the bottom of the box
  (its lowest point 2 mm above the floor, placed by the scooping task frame: grasp -> action
  along +x, action axis up, so a bowl opens upwards), the grains are dropped onto it from just
  above and settle for 0.25 s, then the tool lifts 0.12 m at 0.4 m/s and holds for 0.15 s.  The
  grasp part does not collide with the box (the hand holds the tool over its back wall).  An
  action part too large for the box fails at once ("no contact: ... does not fit"), as a
  frying pan cannot scoop grains out of a small box.
- Bowls (superparaboloids) are thin shells of convex patches (tool_body.py), so grains can lie
  in them.
- Time step 1/120 s, 10 solver iterations.  Failure: no grain ever touched the tool, or the
  action part does not fit in the box ("no contact").
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from .placement import jitter_rotation, task_rotation
from .tool_body import ToolGeometry
from .world import TABLE_TOP_Z, build_rig, check_finite, static_box

TASK = "scooping_grains"
DT_S = 1 / 120
SOLVER_ITERATIONS = 10
GRAIN_R = 0.0145
GRAIN_MASS_KG = 0.001
GRAINS = (5, 7, 2)
BOX_INNER_HALF = (0.5 * 5 * 2 * GRAIN_R + 0.005, 0.5 * 7 * 2 * GRAIN_R + 0.005)
SETTLE_S = 0.25
LIFT_M, LIFT_SPEED, HOLD_S = 0.12, 0.4, 0.15
ABOVE_M = 0.015
WALL_H = 0.08
SCORE_RANGE = (0.0, float(np.prod(GRAINS)))  # grains lifted


def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    rot = jitter_rotation(rng, 2.0 * jitter) @ task_rotation(geom, TASK)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"]) @ rot.T
    floor_z = TABLE_TOP_Z
    mid = 0.5 * (act.max(axis=0) + act.min(axis=0))
    offset = np.array([-mid[0], -mid[1], floor_z + 0.002 - act[:, 2].min()])
    offset[:2] += rng.uniform(-1, 1, 2) * 0.003 * jitter
    inner = np.array(BOX_INNER_HALF)
    if np.any(np.ptp(act[:, :2], axis=0) / 2 > inner - 0.002) and not visual:
        return np.nan, "no contact: the action part does not fit in the box", {}
    t = 0.01
    box = [static_box(c, (inner[0] + 2 * t, inner[1] + 2 * t, t), (0, 0, floor_z - t))]
    for sx in (-1, 1):
        box.append(static_box(c, (t, inner[1] + 2 * t, WALL_H / 2),
                              (sx * (inner[0] + t), 0, floor_z + WALL_H / 2)))
    for sy in (-1, 1):
        box.append(static_box(c, (inner[0], t, WALL_H / 2),
                              (0, sy * (inner[1] + t), floor_z + WALL_H / 2)))
    rig = build_rig(c, geom, rot, offset, [(p.JOINT_PRISMATIC, (0, 0, 1), offset)], visual=visual)
    for link, owner in zip(rig.tool_links, geom.piece_part):
        if owner == "grasp":
            for b in box:
                c.setCollisionFilterPair(rig.body, b, link, -1, 0)
    # grains on a lattice just above the action part
    top = float(offset[2] + act[:, 2].max())
    nx, ny, nz = GRAINS
    pitch = 2 * GRAIN_R + 0.0005
    gx = (np.arange(nx) - (nx - 1) / 2) * pitch
    gy = (np.arange(ny) - (ny - 1) / 2) * pitch
    col = c.createCollisionShape(p.GEOM_SPHERE, radius=GRAIN_R)
    grains = []
    for k in range(nz):
        for x in gx:
            for y in gy:
                j = rng.uniform(-1, 1, 2) * 0.001
                g = c.createMultiBody(GRAIN_MASS_KG, col,
                                      basePosition=[x + j[0], y + j[1], top + GRAIN_R + 0.002 + k * pitch],
                                      useMaximalCoordinates=True)
                c.changeDynamics(g, -1, lateralFriction=0.5, rollingFriction=1e-4)
                grains.append(g)
    scene = {"rig": rig, "targets": grains + box}
    if visual:
        return np.nan, "", scene
    ids = set(grains)
    touched = False
    for _ in range(int(SETTLE_S / DT_S)):
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=500)
        c.stepSimulation()
        touched = touched or any(cp[2] in ids for cp in c.getContactPoints(bodyA=rig.body))
    lift = int(LIFT_M / LIFT_SPEED / DT_S)
    for step in range(lift + int(HOLD_S / DT_S)):
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL,
                                targetVelocity=LIFT_SPEED if step < lift else 0.0, force=500)
        c.stepSimulation()
        if not touched:
            touched = any(cp[2] in ids for cp in c.getContactPoints(bodyA=rig.body))
    if not touched:
        return np.nan, "no contact", scene
    pos = np.array([c.getBasePositionAndOrientation(g)[0] for g in grains])
    check_finite(pos)
    bottom = c.getJointState(rig.body, 0)[0] + offset[2] + act[:, 2].min()
    return float(np.sum(pos[:, 2] - GRAIN_R >= bottom + ABOVE_M - 1e-9)), "", scene
