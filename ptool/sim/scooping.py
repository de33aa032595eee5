"""Scooping grains.

Authors' Gazebo world: 5 x 7 x 5 small spheres (radius 14.5 mm, 0.1 g) in a box; the tool
scoops and lifts; the score is the number of grains resting at least 1.5 cm above the bottom of
the action part once lifted.

PyBullet translation and departures:

- 64 grains (8 x 8 x 1 instead of the authors' 5 x 7 x 5), radius GRAIN_R = 5 mm (not 14.5:
  the fitted bowls of spoons, forks and tablespoons are smaller than a 2 cm grain, and held
  none of the 10 mm grains of the previous world), 1 g each (1.9 g/cm3, between a rice grain
  and a glass bead; 0.1 g against a tool of up to 1 kg makes the contact solver jitter),
  friction 0.5, dropped on the action part from just above it.
- The box is sized to what it holds: its inside is the grain lattice's footprint or the action
  part's, whichever is larger, plus 5 mm (8 mm around an action part), with 8 cm walls.
  Departure from an earlier world, whose fixed 15.5 x 21.3 cm box failed every bowl ("does
  not fit") although people rate bowls as the best scoops.
- The action part starts at the bottom of the box (lowest point 2 mm above the floor, placed
  by the scooping task frame: grasp -> action along +x, action axis up, so a bowl opens
  upwards; a one-part bowl is placed by its opening alone).  Only the action
  part touches the grains and the box: the grasp part is held by the hand, over the wall.
- The hand holds the grasp part's centre: a prismatic lift, then the wrist, a revolute joint
  about the horizontal axis across the tool (y) at the grasp, whose motor gives at most
  WRIST_TORQUE_NM = 1 N m (a hand's grip on a handle).  Departure: the previous wrist turned
  about the action part's centre with 200 N m, so a frying pan was carried as steadily as a
  spoon; held by its handle, a tool whose weight pulls more than 1 N m about the grasp (a
  20 cm pan of 1 kg, about 1.8 N m) droops and pours its grains, a light one (spoon, ladle, a
  0.3 kg pan) is held.
- The scoop: the grains settle for 0.2 s; the tool is lifted LIFT_M = 0.25 m in 0.3 s while
  the wrist tips its far end down by TILT_RAD = 25 degrees, then held for 0.6 s.  Departure:
  the authors lift straight up, and a flat plate then carries every grain dropped on it;
  tipped, loose grains roll off anything that is not a cavity.  25 degrees, not the previous
  world's 60 (which emptied all but cavities deeper than wide): the wrist's limit, not a steep
  tilt, now takes the grains off heavy pans.  Far end down (with gravity, the way a heavy
  tool droops): fitted bowls often open a little towards the handle (the ladle's by 35
  degrees), and tipping the far end up turned them over (full ToolWeb run: per-tool Spearman
  0.479 far end up against 0.556 down).  Lifted 0.25 m (was 0.15) so that a tool reaching
  28 cm from the grasp, tipped 25 degrees (12 cm lower at its far end), still ends above the
  rim.
- Score: the grains above the box's rim at the end, i.e. carried out of the box; in [0, 64].
  At the end of the lift, the grains lying on the box floor (within FLOOR_TOL_M = 1 mm) are
  removed: they cannot climb 8 cm back over the rim, so this changes no score and saves their
  contacts during the hold (side by side on 30 ToolWeb p-tools: 0.12 CPU s per run against
  0.14 for the previous world with 49 grains and no removal).
- Bowls (superparaboloids) are thin shells of convex patches (tool_body.py), so grains can lie
  in them.
- Time step 1/120 s, 10 solver iterations.  Failure: no grain ever touched the action part
  ("no contact").
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from .placement import jitter_rotation, placement
from .tool_body import ToolGeometry
from .world import TABLE_TOP_Z, build_rig, check_finite, static_box

TASK = "scooping_grains"
DT_S = 1 / 120
SOLVER_ITERATIONS = 10
GRAIN_R = 0.005
GRAIN_MASS_KG = 0.001      # 1.9 g/cm3, between a rice grain and a glass bead; solver as before
GRAINS = (8, 8, 1)
PITCH_M = 2 * GRAIN_R + 0.0005
MARGIN_M = 0.005          # between the action part (or the grain lattice) and the box walls
SETTLE_S = 0.2
LIFT_M, LIFT_S, HOLD_S = 0.25, 0.3, 0.6
LIFT_FORCE_N = 500        # the arm's lift: stiff, as before (only the wrist gives)
TILT_RAD = np.deg2rad(25)  # the scoop is tipped (far end down) while lifted: loose grains roll
WRIST_TORQUE_NM = 1.0      # the most the hand's wrist holds about the grasp: heavy tools droop
WALL_H = 0.08
FLOOR_TOL_M = 0.001  # a grain this close to the box floor lies on it (out of the scoop)
SCORE_RANGE = (0.0, float(np.prod(GRAINS)))  # grains carried out of the box


def build_box(c, inner, floor_z) -> list:
    """A static open box: floor top at ``floor_z``, inside half-extents ``inner`` (2,), m."""
    t = 0.01
    box = [static_box(c, (inner[0] + 2 * t, inner[1] + 2 * t, t), (0, 0, floor_z - t))]
    for sx in (-1, 1):
        box.append(static_box(c, (t, inner[1] + 2 * t, WALL_H / 2),
                              (sx * (inner[0] + t), 0, floor_z + WALL_H / 2)))
    for sy in (-1, 1):
        box.append(static_box(c, (inner[0], t, WALL_H / 2),
                              (0, sy * (inner[1] + t), floor_z + WALL_H / 2)))
    return box


def drop_grains(c, rng, top_z) -> list:
    """The grain lattice (GRAINS), its lowest layer just above ``top_z``; returns body ids."""
    nx, ny, nz = GRAINS
    gx = (np.arange(nx) - (nx - 1) / 2) * PITCH_M
    gy = (np.arange(ny) - (ny - 1) / 2) * PITCH_M
    col = c.createCollisionShape(p.GEOM_SPHERE, radius=GRAIN_R)
    grains = []
    for k in range(nz):
        for x in gx:
            for y in gy:
                j = rng.uniform(-1, 1, 2) * 0.001
                g = c.createMultiBody(GRAIN_MASS_KG, col, basePosition=[
                    x + j[0], y + j[1], top_z + GRAIN_R + 0.002 + k * PITCH_M],
                    useMaximalCoordinates=True)
                c.changeDynamics(g, -1, lateralFriction=0.5, rollingFriction=1e-4)
                grains.append(g)
    return grains


def drop_left_behind(c, grains, floor_z) -> list:
    """Remove the grains lying on the box floor (they cannot climb back over the rim, so they
    cannot score: this only saves their contacts); returns the ids of the others."""
    z = np.array([c.getBasePositionAndOrientation(g)[0][2] for g in grains])
    check_finite(z)
    for g in np.asarray(grains)[z - GRAIN_R < floor_z + FLOOR_TOL_M]:
        c.removeBody(int(g))
    return [g for g, zz in zip(grains, z) if zz - GRAIN_R >= floor_z + FLOOR_TOL_M]

def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    rot = jitter_rotation(rng, 2.0 * jitter) @ placement(geom, TASK)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"]) @ rot.T
    floor_z = TABLE_TOP_Z
    mid = 0.5 * (act.max(axis=0) + act.min(axis=0))
    offset = np.array([-mid[0], -mid[1], floor_z + 0.002 - act[:, 2].min()])
    offset[:2] += rng.uniform(-1, 1, 2) * 0.003 * jitter
    lattice = 0.5 * PITCH_M * np.array(GRAINS[:2], float)
    inner = np.maximum(lattice, 0.5 * np.ptp(act[:, :2], axis=0) + 0.003) + MARGIN_M  # (2,) m
    box = build_box(c, inner, floor_z)
    grasp = offset  # the grasp part's centre (the canonical origin): the hand and its wrist
    rig = build_rig(c, geom, rot, offset, [(p.JOINT_PRISMATIC, (0, 0, 1), grasp),
                                           (p.JOINT_REVOLUTE, (0, 1, 0), grasp)], visual=visual)
    grains = drop_grains(c, rng, float(offset[2] + act[:, 2].max()))
    for link, owner in zip(rig.tool_links, geom.piece_part):
        if owner == "grasp":  # held by the hand, out of the grains: only the action part scoops
            for b in box + grains:
                c.setCollisionFilterPair(rig.body, b, link, -1, 0)
    scene = {"rig": rig, "targets": grains + box}
    if visual:
        return np.nan, "", scene
    ids = set(grains)
    touched = False
    lift, hold = int(LIFT_S / DT_S), int(HOLD_S / DT_S)
    settle = int(SETTLE_S / DT_S)
    for step in range(settle + lift + hold):
        moving = settle <= step < settle + lift
        if step == settle + lift:
            grains = drop_left_behind(c, grains, floor_z)
        c.setJointMotorControlArray(rig.body, [0, 1], p.VELOCITY_CONTROL, targetVelocities=[
            LIFT_M / LIFT_S if moving else 0.0, TILT_RAD / LIFT_S if moving else 0.0],
            forces=[LIFT_FORCE_N, WRIST_TORQUE_NM])
        c.stepSimulation()
        touched = touched or any(cp[2] in ids for cp in c.getContactPoints(bodyA=rig.body))
    if not touched:
        return np.nan, "no contact", scene
    pos = np.array([c.getBasePositionAndOrientation(g)[0] for g in grains]).reshape(-1, 3)
    check_finite(pos)
    return float(np.sum(pos[:, 2] - GRAIN_R > floor_z + WALL_H)), "", scene
