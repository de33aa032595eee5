"""Lifting a pancake.

Authors' Gazebo world: a pancake of 1 cm spheres on a ring of 4 cm radius around a centre
sphere, joined by soft revolute joints, lying on a block; the tool slides forward at 0.1 m/s
until it hits a back wall, then lifts 0.15 m.  Score =
max(0, 4 - (2 - f) (1 + tilt / (pi/2)) max(1, |dz| / 0.04)), f = fraction of spheres within
1 cm of a plane fitted to them, tilt = that plane's angle to horizontal, dz = error of the
pancake centre's height against the expected lifted height.

PyBullet translation and departures:

- The pancake is ONE floating-base multibody: the centre sphere is the base; 8 spokes, each an
  inner sphere at 2 cm and an outer sphere at 4 cm (17 spheres, 50 g in all), each hinged to the
  one inside it by a revolute joint about the tangent.  "Soft" joints become velocity motors
  with target 0 and a 0.5 mN m force limit (they yield under larger torques); a free hinge (no
  motor) or a position motor was unstable at 1/120 s, and every sphere gets the rotational
  inertia 1e-6 kg m^2 for the same reason.  Departure (issue 13): the limit was 20 mN m, about
  18 times the weight's torque on an inner hinge (1.1 mN m), so the pancake was rigid and a
  fork held it as flat as a spatula; at 0.5 mN m the part beyond a narrow support droops
  (the outer hinges, loaded by 0.3 mN m, still hold), as a real pancake does.  (The authors' exact sphere count is not given; 17
  keeps a run cheap.)
- Departure (issue 13): spheres of 6 mm diameter (the authors' are 1 cm): a real pancake is a
  few mm thick, and no blade fitted thicker than 5 mm could get under 1 cm spheres, so the
  world scored the pancake pinched against the back wall and dragged up by friction; and the
  back wall is smooth (friction 0), so a pinched pancake slides down.  Chinese knives rose from
  1.6 to 2.3, squeegees fell from 2.4 to 1.4 (ToolWeb subset of 437 p-tools).
- The pancake lies on the table (the "block"); a static back wall stands 1 cm beyond it.
- Placement: lifting task frame (grasp -> action along +x, action axis up); the lowest point of
  the ACTION part rests 0.5 mm above the table top, its front 5 mm behind the pancake.  The grasp
  part does not collide with the table, the wall or the pancake (in the authors' world the hand's
  arm holds the tool above the block; with a generic placement a thick handle would otherwise
  keep a thin blade from reaching the table, or shove and carry the pancake in the blade's place;
  not colliding with the pancake is a departure of issue 13's rework).
- Motions: prismatic x at 0.1 m/s (force limit 50 N) until the tool touches the wall or stops
  moving for 0.15 s (pancake jammed against the wall), then prismatic z up 0.15 m at 0.15 m/s
  (speed not given by the authors), then 0.3 s of holding before scoring.
- Departure: while lifting, the hand holds its place along x with at most HOLD_X_FORCE_N = 1 N
  (was 50 N).  A tool that cannot get under the pancake pinched it against the back wall with
  up to 50 N and carried it up by friction; a person lifts a pancake from below and does not
  squeeze it against a wall.  At 1 N the friction it can give (about 0.24 N) is below the
  pancake's weight (0.49 N).
- Departure: a pancake whose centre rose less than MIN_RISE_FRAC = 1/2 of LIFT_M scores 0.  The
  authors' formula gives a pancake left on the table 0 to 0.25 by how flat it stayed (flat and
  level: 4 - 3.75), so it ranked the tools that failed the task by how they pushed it; a pancake
  not lifted is the job not done.
- Departure (issue 13): a jittered trial's rotation keeps its yaw and roll but not its pitch
  (about y, across the slide; `felt_jitter`).  A person slides a spatula along the pan by
  feel, its front edge down; a pitch of 1.3 degrees lifts the front of a 22 cm blade 5 mm, above
  the pancake spheres' centres, which the world scored as a tool that cannot get under.
- Time step 1/120 s, 10 solver iterations.  Failure: the tool never touched the pancake
  ("no contact"); the tool cannot move at all ("stuck").
"""
from __future__ import annotations

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from .placement import jitter_rotation, placement
from .tool_body import ToolGeometry
from .world import TABLE_TOP_Z, build_rig, check_finite, static_box

TASK = "lifting_pancake"
DT_S = 1 / 120
SOLVER_ITERATIONS = 10
SPHERE_R = 0.003  # a 6 mm thick pancake: a blade can get under its rim (1 cm spheres: none could)
RING_RADII = (0.02, 0.04)
N_SPOKES = 8
PANCAKE_MASS_KG = 0.05
SLIDE_SPEED = 0.1
LIFT_M = 0.15
LIFT_SPEED = 0.15
HOLD_S = 0.3
JOINT_FRICTION_NM = 0.0005  # a floppy pancake: droops beyond a narrow support
WALL_FRICTION = 0.0  # a smooth back wall: a pancake pinched against it is not lifted by friction
HOLD_X_FORCE_N = 1.0  # while lifting the hand holds x by at most this: it does not pinch
MIN_RISE_FRAC = 0.5  # a pancake whose centre rose less than this share of LIFT_M scores 0
SCORE_RANGE = (0.0, 3.0)  # the authors' lifting score: at best 4 - 1 (f = 1, flat, at height)


def build_pancake(c, center_xy, rng=None):
    """The pancake multibody; returns its body id."""
    n = 1 + N_SPOKES * len(RING_RADII)
    m = PANCAKE_MASS_KG / n
    z = TABLE_TOP_Z + SPHERE_R
    base_col = c.createCollisionShape(p.GEOM_SPHERE, radius=SPHERE_R)
    masses, cols, poss, inert, parents, jtypes, axes = [], [], [], [], [], [], []
    for k in range(N_SPOKES):
        th = 2 * np.pi * k / N_SPOKES
        u = np.array([np.cos(th), np.sin(th), 0.0])
        tang = [-np.sin(th), np.cos(th), 0.0]
        prev_r, parent = 0.0, 0
        for r in RING_RADII:
            # link frame at the hinge, halfway from the parent sphere; sphere further out
            half = 0.5 * (r - prev_r)
            col = c.createCollisionShape(p.GEOM_SPHERE, radius=SPHERE_R,
                                         collisionFramePosition=(u * half).tolist())
            masses.append(m)
            cols.append(col)
            # position relative to the parent's link frame (parent sphere at +half_prev from it)
            poss.append((u * (half if parent == 0 else (0.5 * (prev_r - prev_prev) + half))).tolist())
            inert.append((u * half).tolist())
            parents.append(parent)
            jtypes.append(p.JOINT_REVOLUTE)
            axes.append(tang)
            prev_prev, prev_r = prev_r, r
            parent = len(masses)
    body = c.createMultiBody(
        baseMass=m, baseCollisionShapeIndex=base_col, basePosition=[center_xy[0], center_xy[1], z],
        linkMasses=masses, linkCollisionShapeIndices=cols, linkVisualShapeIndices=[-1] * len(masses),
        linkPositions=poss, linkOrientations=[[0, 0, 0, 1]] * len(masses),
        linkInertialFramePositions=inert, linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(masses),
        linkParentIndices=parents, linkJointTypes=jtypes, linkJointAxis=axes)
    nj = len(masses)
    for j in range(-1, nj):
        # tiny spheres have a tiny inertia, which Featherstone integrates unstably at 1/120 s:
        # give every sphere the inertia of a 1 cm, 30 g ball (mass unchanged)
        c.changeDynamics(body, j, lateralFriction=0.4, linearDamping=0.0, angularDamping=0.0,
                         localInertiaDiagonal=[1e-6] * 3)
    c.setJointMotorControlArray(body, list(range(nj)), p.VELOCITY_CONTROL,
                                targetVelocities=[0.0] * nj, forces=[JOINT_FRICTION_NM] * nj)
    return body


def sphere_positions(c, body) -> np.ndarray:
    base = np.asarray(c.getBasePositionAndOrientation(body)[0])
    nj = c.getNumJoints(body)
    links = np.array([s[0] for s in c.getLinkStates(body, list(range(nj)))])
    return np.vstack([base, links])


def pancake_score(points: np.ndarray, center_z: float, expected_z: float) -> float:
    """The authors' lifting score from sphere centres (n, 3) and the centre's height (m) against
    the expected lifted height (m); 0 when the centre rose less than MIN_RISE_FRAC of LIFT_M."""
    if center_z < expected_z - (1.0 - MIN_RISE_FRAC) * LIFT_M:
        return 0.0
    cen = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - cen)
    normal = vt[2]
    dist = np.abs((points - cen) @ normal)
    f = float(np.mean(dist <= 0.01))
    tilt = float(np.arccos(min(1.0, abs(normal[2]))))
    dz = center_z - expected_z
    return max(0.0, 4.0 - (2.0 - f) * (1.0 + tilt / (np.pi / 2)) * max(1.0, abs(dz) / 0.04))


def felt_jitter(rng: np.random.Generator, deg: float) -> np.ndarray:
    """`jitter_rotation` (3, 3) without its pitch: the rotation vector's y component (across
    the slide) is dropped, as a hand keeps a blade's front edge on the pan by feel."""
    rotvec = Rotation.from_matrix(jitter_rotation(rng, deg)).as_rotvec()
    rotvec[1] = 0.0
    return Rotation.from_rotvec(rotvec).as_matrix()


def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    rot = felt_jitter(rng, 2.0 * jitter) @ placement(geom, TASK)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"]) @ rot.T
    pan_xy = np.array([0.0, 0.0]) + rng.uniform(-1, 1, 2) * 0.003 * jitter
    r_out = RING_RADII[-1] + SPHERE_R
    front = pan_xy[0] - r_out - 0.005
    offset = np.array([front - act[:, 0].max(), pan_xy[1] - act[:, 1].mean(),
                       TABLE_TOP_Z + 0.0005 - act[:, 2].min()])
    wall_x = pan_xy[0] + r_out + 0.01
    wall = static_box(c, (0.01, 0.15, 0.03), (wall_x + 0.01, 0.0, TABLE_TOP_Z + 0.03),
                      friction=WALL_FRICTION)
    tbl = static_box(c, (0.6, 0.6, 0.02), (0.0, 0.0, TABLE_TOP_Z - 0.02))
    pancake = build_pancake(c, pan_xy)
    grasp_pt = offset.copy()
    rig = build_rig(c, geom, rot, offset,
                    [(p.JOINT_PRISMATIC, (1, 0, 0), grasp_pt), (p.JOINT_PRISMATIC, (0, 0, 1), grasp_pt)],
                    visual=visual)
    for link, owner in zip(rig.tool_links, geom.piece_part):
        if owner == "grasp":  # the hand holds the handle clear of table, wall and pancake
            for other, n_links in ((wall, 0), (tbl, 0), (pancake, c.getNumJoints(pancake))):
                for j in range(-1, n_links):
                    c.setCollisionFilterPair(rig.body, other, link, j, 0)
    scene = {"rig": rig, "targets": [pancake, wall]}
    if visual:
        return np.nan, "", scene
    # let the pancake settle
    for _ in range(6):
        c.stepSimulation()
    z0 = float(sphere_positions(c, pancake)[:, 2].mean())
    touched = False
    slow = 0
    steps = int(0.25 / SLIDE_SPEED / DT_S)
    x_prev = 0.0
    moved = False
    for step in range(steps):
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=SLIDE_SPEED, force=50)
        c.setJointMotorControl2(rig.body, 1, p.VELOCITY_CONTROL, targetVelocity=0, force=200)
        c.stepSimulation()
        x = c.getJointState(rig.body, 0)[0]
        touched = touched or bool(c.getContactPoints(bodyA=rig.body, bodyB=pancake))
        if c.getContactPoints(bodyA=rig.body, bodyB=wall):
            break
        if x - x_prev < 0.1 * SLIDE_SPEED * DT_S:
            slow += 1
            if slow * DT_S >= 0.15:
                break
        else:
            slow, moved = 0, True
        x_prev = x
    if not touched:
        return np.nan, ("no contact" if moved else "stuck"), scene
    lift_steps = int(LIFT_M / LIFT_SPEED / DT_S)
    for step in range(lift_steps + int(HOLD_S / DT_S)):
        v = LIFT_SPEED if step < lift_steps else 0.0
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=0,
                                force=HOLD_X_FORCE_N)
        c.setJointMotorControl2(rig.body, 1, p.VELOCITY_CONTROL, targetVelocity=v, force=200)
        c.stepSimulation()
    spheres = sphere_positions(c, pancake)
    check_finite(spheres)
    check_finite(c.getLinkState(rig.body, rig.tool_links[0])[0])
    return pancake_score(spheres, float(spheres[:, 2].mean()), z0 + LIFT_M), "", scene
