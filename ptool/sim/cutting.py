"""Cutting lasagne.

Authors' Gazebo world: a 10 x 10 grid of 1 cm spheres (10 g) in two layers joined by vertical
prismatic joints; the tool moves along x at 0.5 m/s, 0.25 m/s after contact.  Score =
(1 - median displacement of the spheres that moved at least 1 mm) x (1 - fraction of spheres
displaced at least 5 cm).

PyBullet translation and departures:

- Each of the 100 columns (a bottom and a top sphere, 1 cm diameter, 10 g each) is ONE capsule
  of radius 5 mm and height 2 cm: the two layers move together (the authors' vertical joint
  between them never matters when the tool moves horizontally).
- Departure: the lasagne holds together.  Each column stands on two horizontal prismatic joints
  (x, then y) whose friction, COHESION_N = 1 N (a velocity motor with target 0), is the force that
  shears a column off its neighbours and the dish: a column yields only when pushed harder and
  stays where it was pushed (plastic, as cooked pasta is).  The previous world had no gravity
  and free columns with damping 0.9, so anything that touched them swept them along and every
  tool parted the lasagne; 43 % of the tools scored within 1 % of the top.
- Columns on a 10.5 mm pitch (0.5 mm gaps): any blade must part them, yet neighbours do not
  touch at rest.  They do not touch the table.
- Placement: the action part's THINNEST axis (a blade's normal) lies across the cut (along y),
  grasp -> action as close as possible to down; the lowest point of the action part 1 mm above
  the table top, its front 5 mm before the grid, centred between two rows of columns.
  (Departure: the task frame's "action axis along y" put most blades flat, sweeping the dish.)
- Motion: prismatic x at 0.5 m/s, 0.25 m/s once it has touched the lasagne (force limit 100 N),
  until the action part has left the grid's far side.
- Score (departure): 1 - mean over the columns of min(1, d / 5 mm), d a column's horizontal
  displacement: 1 = nothing moved (a clean cut), 0 = every column moved by a sphere radius or
  more (crushed or dragged).  The authors' (1 - median displacement in metres) x (1 - share
  moved 5 cm) stays within a few hundredths of 1 for anything that does not sweep the dish.
- Time step 1/60 s (the blade moves 4 mm per step; 1/120 s cost 1.8x the old world's CPU time
  and gave per-tool Spearman 0.54 instead of 0.51), 10 solver iterations.  Failure: the tool
  never touched the lasagne ("no contact"); no progress for 0.3 s ("stuck"); not across in 1.5
  times the time at cutting speed ("timeout": a blunt body ploughing the lasagne).
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from .placement import jitter_rotation, placement
from .tool_body import ToolGeometry
from .world import TABLE_TOP_Z, StallWatch, build_rig, check_finite, table

TASK = "cutting_lasagna"
DT_S = 1 / 60  # the blade moves 4 mm per step at 0.25 m/s
SOLVER_ITERATIONS = 10
N_GRID = 10
SPHERE_R = 0.005
PITCH_M = 0.0105  # 0.5 mm gaps: any blade must part the columns, yet they do not touch
SPHERE_MASS_KG = 0.01
COLUMN_FRICTION = 0.3
COHESION_N = 1.0  # force that shears a column off its neighbours and the dish
SPEED_FREE, SPEED_CUT = 0.5, 0.25
MESS_M = SPHERE_R  # a column displaced by its own radius or more is a mess
SCORE_RANGE = (0.0, 1.0)  # 1 - mean column displacement in MESS_M (capped at 1 per column)


def build_lasagne(c, tbl):
    """100 two-layer columns, each a capsule on two horizontal prismatic joints (x then y)
    whose friction is the lasagne's cohesion: a column yields to COHESION_N and stays where it
    is pushed.  Returns the 100 body ids (row-major)."""
    col = c.createCollisionShape(p.GEOM_CAPSULE, radius=SPHERE_R, height=2 * SPHERE_R)
    half = N_GRID * PITCH_M / 2
    xs = -half + PITCH_M * (np.arange(N_GRID) + 0.5)
    bodies = []
    for i in range(N_GRID):
        for j in range(N_GRID):
            b = c.createMultiBody(
                baseMass=0, baseCollisionShapeIndex=-1,
                basePosition=[xs[i], xs[j], TABLE_TOP_Z + 2 * SPHERE_R + 5e-4],
                linkMasses=[1e-3, 2 * SPHERE_MASS_KG], linkCollisionShapeIndices=[-1, col],
                linkVisualShapeIndices=[-1, -1], linkPositions=[[0, 0, 0]] * 2,
                linkOrientations=[[0, 0, 0, 1]] * 2, linkInertialFramePositions=[[0, 0, 0]] * 2,
                linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2, linkParentIndices=[0, 1],
                linkJointTypes=[p.JOINT_PRISMATIC] * 2, linkJointAxis=[[1, 0, 0], [0, 1, 0]])
            c.changeDynamics(b, 1, lateralFriction=COLUMN_FRICTION)
            c.setJointMotorControlArray(b, [0, 1], p.VELOCITY_CONTROL, targetVelocities=[0, 0],
                                        forces=[COHESION_N] * 2)
            c.setCollisionFilterPair(b, tbl, 1, -1, 0)
            bodies.append(b)
    return bodies


def displacements(c, bodies) -> np.ndarray:
    """(n,) horizontal displacement of each column from its start, m."""
    q = np.array([[st[0] for st in c.getJointStates(b, [0, 1])] for b in bodies])
    check_finite(q)
    return np.linalg.norm(q, axis=1)


def lasagne_score(d: np.ndarray) -> float:
    """Cut quality from per-column displacements ``d`` (n,) in m: 1 - the mean of
    min(1, d / MESS_M).  1 = no column moved (a clean cut), 0 = every column displaced by
    MESS_M or more (the lasagne crushed or dragged)."""
    return 1.0 - float(np.mean(np.minimum(1.0, np.asarray(d, float) / MESS_M)))


def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    rot = jitter_rotation(rng, 2.0 * jitter) @ placement(geom, TASK)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"]) @ rot.T
    half = N_GRID * PITCH_M / 2
    start_x = -half - 0.005
    offset = np.array([start_x - act[:, 0].max(),
                       -0.5 * (act[:, 1].max() + act[:, 1].min()) + rng.uniform(-1, 1) * 0.001 * jitter,
                       TABLE_TOP_Z + 0.001 - act[:, 2].min()])
    tbl = table(c)
    bodies = build_lasagne(c, tbl)
    rig = build_rig(c, geom, rot, offset, [(p.JOINT_PRISMATIC, (1, 0, 0), offset)], visual=visual)
    scene = {"rig": rig, "targets": bodies}
    if visual:
        return np.nan, "", scene
    food = set(bodies)
    travel = 2 * half + 0.01 + float(np.ptp(act[:, 0]))
    touched = False
    watch = StallWatch(SPEED_CUT, DT_S, 0.0)
    max_steps = int(1.5 * travel / SPEED_CUT / DT_S) + 1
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
    d = displacements(c, bodies)
    return lasagne_score(d), "", scene
