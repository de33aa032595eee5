"""Hammering a nail.

Authors' Gazebo world: a 12.5 x 12.5 x 20 mm nail of 0.1 kg standing in a block, held by a
vertical prismatic joint with damping 10 and friction 300; the tool hangs from a 0.3 m arm on a
revolute elbow about y driven by a constant 2 N m torque until it touches the nail; 500 steps
(0.5 s) after first contact, the score is how far the nail went down (m).

PyBullet translation and departures:

- The nail is one multibody: the block (static base) and the nail as a prismatic-z link.  Joint
  friction 300 N becomes a velocity motor with target 0 and force limit 300 N; damping 10 is the
  joint damping.  Departure: the nail stands out 50 mm (not 15) and can be driven 50 mm (joint
  limit): sinking it costs 15 J, more than all but a few ToolWeb tools deliver, so the best tools
  are told apart instead of all reaching the end of a 15 mm travel (52 % of the tools did).
- The tool is placed by the hammering task frame (grasp -> action along +z, action axis along
  +x), its grasp centre 0.3 m from the elbow along the arm (+z); the nail stands where the action
  part's centre passes at 90 degrees, its top 2 mm below the lowest point of the action part's
  face at that angle, so every p-tool meets it with its action part (no hand placement).
- Departure: the swing, not a constant 2 N m torque (whose 3 J of work over a quarter turn is
  the same for every tool, so light tools were flung hardest).  A person swings at a roughly
  fixed speed: the elbow is a velocity motor at SWING_RAD_S = 10 rad/s (4 m/s at 0.4 m; torque
  at most 20 N m), started 30 degrees before the nail at full speed, and released (torque 0) at
  first contact.  The blow is the tool's own kinetic energy, 1/2 I w^2, so it grows with the
  tool's mass and with how far out that mass sits (a hammer's head), and it is delivered through
  the head's contact with the nail.  Gravity acts on the tool.
- Time step 1/1000 s (at 1/240 s a thin part moving 4 m/s tunnels 17 mm into the nail per step),
  10 solver iterations; the run stops once the nail has stopped for 0.03 s after contact,
  otherwise 0.3 s after it.
- Failure: no contact within 0.3 s or a swing past 170 degrees ("no contact").
- Score: nail depth, m, in [0, 0.05].
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from .placement import jitter_rotation, placement
from .tool_body import ToolGeometry
from .world import TABLE_TOP_Z, build_rig, check_finite, in_contact

TASK = "hammering_nail"
DT_S = 1 / 1000  # the head moves 3-5 mm per step: coarser steps tunnel into the nail
SOLVER_ITERATIONS = 10
ARM_M = 0.3
SWING_RAD_S = 10.0    # the arm swings the tool at a fixed angular speed (0.4 m from the elbow: 4 m/s)
ARM_TORQUE_NM = 20.0  # the most the arm can apply to reach that speed
NAIL_HALF = (0.00625, 0.00625, 0.030)  # 12.5 x 12.5 mm, 60 mm long (50 mm stand out)
NAIL_MASS_KG = 0.1
NAIL_FRICTION_N = 300.0
NAIL_DAMPING = 10.0
NAIL_TRAVEL_M = 0.05   # a 5 cm nail: the best tools sink it about half-way
AFTER_CONTACT_S = 0.3
START_BEFORE_RAD = np.deg2rad(30)  # the swing starts 30 degrees before the nail, at full speed
STILL_S = 0.03
SCORE_RANGE = (0.0, NAIL_TRAVEL_M)  # nail depth (m)
CONTACT_TIMEOUT_S = 0.3


def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    """Run one trial; return (score, reason, scene) — reason "" when the run is valid."""
    rot = jitter_rotation(rng, 2.0 * jitter) @ placement(geom, TASK)
    pivot = np.array([0.0, 0.0, TABLE_TOP_Z + 0.25])
    offset = pivot + np.array([0.0, 0.0, ARM_M])          # grasp centre
    # where the action part is after a +90 degree swing about y: (x, y, z) -> (z, y, -x)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"])
    act_w = act @ rot.T + (offset - pivot)                 # relative to the pivot
    ac = geom.action_center @ rot.T + (offset - pivot)
    face_low = pivot[2] - float(np.max(act_w[:, 0]))       # lowest point of the face at 90 deg
    nail_xy = np.array([pivot[0] + ac[2], ac[1]]) + rng.uniform(-1, 1, 2) * 0.002 * jitter
    nail_top = face_low - 0.002
    nail_center = np.array([nail_xy[0], nail_xy[1], nail_top - NAIL_HALF[2]])
    block_half = (0.03, 0.03, 0.02)
    # block top at nail_top - NAIL_TRAVEL_M
    block_center = np.array([nail_xy[0], nail_xy[1], nail_top - NAIL_TRAVEL_M - block_half[2]])
    block_col = c.createCollisionShape(p.GEOM_BOX, halfExtents=block_half)
    nail_col = c.createCollisionShape(p.GEOM_BOX, halfExtents=NAIL_HALF)
    nail = c.createMultiBody(
        baseMass=0, baseCollisionShapeIndex=block_col, basePosition=block_center.tolist(),
        linkMasses=[NAIL_MASS_KG], linkCollisionShapeIndices=[nail_col],
        linkVisualShapeIndices=[-1], linkPositions=[(nail_center - block_center).tolist()],
        linkOrientations=[[0, 0, 0, 1]], linkInertialFramePositions=[[0, 0, 0]],
        linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
        linkJointTypes=[p.JOINT_PRISMATIC], linkJointAxis=[[0, 0, 1]])
    c.changeDynamics(nail, 0, jointDamping=NAIL_DAMPING, linearDamping=0, angularDamping=0,
                     jointLowerLimit=-NAIL_TRAVEL_M, jointUpperLimit=0.0)
    c.setJointMotorControl2(nail, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=NAIL_FRICTION_N)

    rig = build_rig(c, geom, rot, offset, [(p.JOINT_REVOLUTE, (0, 1, 0), pivot)], visual=visual)
    scene = {"rig": rig, "targets": [nail]}
    if visual:
        return np.nan, "", scene
    c.resetJointState(rig.body, 0, targetValue=np.pi / 2 - START_BEFORE_RAD,
                      targetVelocity=SWING_RAD_S)
    contact_step = None
    still = 0
    max_steps = int(round((CONTACT_TIMEOUT_S + AFTER_CONTACT_S) / DT_S))
    after = int(round(AFTER_CONTACT_S / DT_S))
    for step in range(max_steps):
        # swing at SWING_RAD_S until the tool meets the nail, then let it go (the blow is the
        # tool's own momentum: energy 1/2 I w^2 grows with the tool's inertia about the elbow)
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=SWING_RAD_S,
                                force=ARM_TORQUE_NM if contact_step is None else 0.0)
        c.stepSimulation()
        angle = c.getJointState(rig.body, 0)[0]
        nail_q, nail_v = c.getJointState(nail, 0)[:2]
        if not np.isfinite(angle) or not np.isfinite(nail_q):
            return np.nan, "unstable physics", scene
        if contact_step is None:
            if in_contact(c, rig.body, nail):
                contact_step = step
            elif angle > np.deg2rad(170) or step * DT_S > CONTACT_TIMEOUT_S:
                return np.nan, "no contact", scene
            continue
        still = still + 1 if abs(nail_v) < 1e-4 else 0
        if still * DT_S >= STILL_S or step - contact_step >= after:
            break
    else:
        return np.nan, "timeout", scene
    check_finite(c.getLinkState(rig.body, rig.tool_links[0])[0])
    depth = -float(c.getJointState(nail, 0)[0])
    return float(np.clip(depth, 0.0, NAIL_TRAVEL_M)), "", scene  # the limit is soft
