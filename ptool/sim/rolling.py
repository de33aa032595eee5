"""Rolling dough.

Authors' Gazebo world: a 10 x 10 grid of 15 mm dough cells with random initial heights 5-15 mm,
each cell on a vertical prismatic joint (damping 1, friction 5); the tool spins about y at
15 rad/s until contact, then at 10 rad/s while pressed down with 100 N and moved across the
dough.  Score = max(0, 10 - 1000 ((mean height - 0.003) + sum of squared height deviations)).

PyBullet translation and departures:

- The dough is 100 single-link multibodies (a fixed collision-free base and a thin box link on
  a prismatic-z joint each), 0.4 mm apart so neighbours never touch.  Measured here: one
  multibody with 100 prismatic links costs about 4x more per step than 100 one-link multibodies
  (its constraint rows span all 100 degrees of freedom, O(n^2)), so we depart from REFERENCE's
  one-multibody advice for the dough.  Joint friction 5 N becomes a velocity motor with target 0 and force limit 5 N;
  damping 1 is the joint damping.  A cell can only be pushed down; its joint limit stops it at 3 mm
  (the height at which the authors' score is perfect), but PyBullet lets the pressed cells
  overshoot it (measured: to -1 mm with the bounded press, -4 mm with the old pure force); the
  score counts every cell at most 3.5 mm high as flat, so the overshoot does not change it.
- Placement (departure, issue 13): the action part's LONGEST axis lies exactly along y,
  horizontal and across the motion, whatever the grasp direction (a roller turns about its long
  axis); grasp -> action as close as possible to (1, 0, -1)/sqrt 2, the handle up and behind.
  The task frame's rule (grasp -> action exact) pushed a rolling pin in end first.
- The spin joint's axis is y through the action part's centre, driven as the authors' (15 rad/s,
  force limit 5 N m) until contact.  Departure (issue 13): once pressed, the roll turns freely
  (ROLL_FRICTION_NM = 0.001 N m of friction), as a rolling pin in the hands or a bottle under
  the palm does, instead of the authors' 10 rad/s drive: the dough and the advance turn it, so
  a round body rolls at its own rate and a body that cannot turn slides.
- Departure (issue 13): the WHOLE tool touches the dough and the table.  A part wider than the
  roller keeps it off the dough (a hammer's head holds its handle up), and a part off the roll
  axis (a mug's handle, a spatula's blade, a hammer's head) meets the dough or the table as the
  roll turns and stops it: only a body that can turn about its long axis rolls.
- The hand's mass, HAND_KG = 0.5 kg, rides on the pressing joint (100 N on a 5 g pencil is not
  a stable system at 1/120 s), and the table stops the tool by a joint limit (100 N on a light
  tool tunnels through the table's box).
- Motions: start with the tool's lowest point 3 mm above the highest cell and the action part's
  centre over the dough's near edge; descend at 0.2 m/s until contact; then press down and move
  along +x at 0.25 m/s (speed not given by the authors) until the action part has crossed the
  far edge.
- The hand pushes forward with at most ADVANCE_N = 50 N (departure, issue 13; was 200 N): the
  friction of a body sliding under the press, 0.6 x 0.8 (the tool's and the dough's friction
  coefficients, which PyBullet multiplies) x (100 N + the hand's 4.9 N), about 50 N.  So the hand
  cannot drag a body that does not turn across the dough, nor tip a flat blade lying on it over
  its edge (that takes the press times the blade's width over its thickness); what crosses the
  dough is what rolls over it, and a tool that cannot stalls ("stuck").
- The press has a bounded speed (departure): the z joint is driven down at most PRESS_SPEED =
  0.2 m/s (the descent's speed) with at most PRESS_N = 100 N (velocity control with a force
  limit), not a pure 100 N force.  A hand presses at a finite speed; a pure force slammed light
  sticks under the cells.
- Score (departure): 10 x the share of the dough's area ROLLED flat, SCORE_RANGE (0, 10).  A
  cell counts when it ends at most H_FLAT = 3.5 mm high (the 3 mm floor + 0.5 mm), weighted by
  the share of its descent made under rolling contact: while the tool's surface slid over it
  along x by at most SLIP_MAX = 0.15 m/s (a body dragged at the 0.25 m/s advance slides at
  about that speed; a rolling one at a fraction of it).  Dough pressed flat by a dragged body
  sticks to it and tears; rolling is what flattens it whole.  The authors' formula is nearly
  10 - 1000 (mean height - 3 mm) (the squared deviations add under 1), so any lowering of the
  mean counted, however patchy, and by whatever motion.
- Time step 1/120 s, 10 solver iterations.  Failure: no contact during the descent ("no
  contact"); no progress for 0.3 s ("stuck").
- Trials differ by their random initial heights (and placement jitter after trial 0).
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from .placement import jitter_rotation, placement
from .tool_body import ToolGeometry
from .world import DUMMY_MASS_KG, TABLE_TOP_Z, StallWatch, build_rig, check_finite, table

TASK = "rolling_dough"
DT_S = 1 / 120
SOLVER_ITERATIONS = 10
N_CELLS = 10
CELL_M = 0.015
CELL_HALF_HEIGHT = 0.0014   # bottom 0.2 mm above the table even at the 3 mm floor
CELL_GAP_M = 0.0004         # neighbouring cells never touch (no cell-cell contacts)
CELL_MASS_KG = 0.01
H_MIN, H_MAX = 0.005, 0.015
H_FLOOR = 0.003
CELL_FRICTION_N = 5.0
CELL_DAMPING = 1.0
PRESS_N = 100.0
PRESS_SPEED = 0.2  # m/s, the press's bounded speed: the hand drives down at most this fast
H_FLAT = 0.0035    # m, a cell at most this high counts as flattened (3 mm floor + 0.5 mm)
ADVANCE_SPEED = 0.25
ADVANCE_N = 50.0  # N, the hand's forward push: a body that slides under the press stalls
DESCENT_SPEED = 0.2
HAND_KG = 0.5  # the hand moving the tool: its mass rides on the pressing joint
SPIN_FREE = 15.0  # rad/s, the authors' spin until contact
SPIN_NM = 5.0
ROLL_FRICTION_NM = 0.001  # N m, the hand's grip on the roll once pressed: it turns freely
SLIP_MAX = 0.15  # m/s, the most the tool's surface may slide over a cell for rolling contact
SCORE_RANGE = (0.0, 10.0)  # 10 x the share of the dough's area rolled flat (10 = all cells)


def build_dough(c, heights: np.ndarray):
    """Dough cells; cell (i, j) top at TABLE_TOP_Z + heights[i, j].  Returns a list of body ids
    (one single-link multibody per cell, row-major)."""
    col = c.createCollisionShape(p.GEOM_BOX, halfExtents=[CELL_M / 2 - CELL_GAP_M / 2,
                                                          CELL_M / 2 - CELL_GAP_M / 2,
                                                          CELL_HALF_HEIGHT])
    half = N_CELLS * CELL_M / 2
    xs = -half + CELL_M * (np.arange(N_CELLS) + 0.5)
    bodies = []
    for i in range(N_CELLS):
        for j in range(N_CELLS):
            h = float(heights[i, j])
            b = c.createMultiBody(
                baseMass=0, baseCollisionShapeIndex=-1,
                basePosition=[xs[i], xs[j], TABLE_TOP_Z + h - CELL_HALF_HEIGHT],
                linkMasses=[CELL_MASS_KG], linkCollisionShapeIndices=[col],
                linkVisualShapeIndices=[-1], linkPositions=[[0, 0, 0]],
                linkOrientations=[[0, 0, 0, 1]], linkInertialFramePositions=[[0, 0, 0]],
                linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
                linkJointTypes=[p.JOINT_PRISMATIC], linkJointAxis=[[0, 0, 1]])
            c.changeDynamics(b, 0, jointDamping=CELL_DAMPING, linearDamping=0, angularDamping=0,
                             lateralFriction=0.8, jointLowerLimit=H_FLOOR - h, jointUpperLimit=0.0)
            c.setJointMotorControl2(b, 0, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                    force=CELL_FRICTION_N)
            bodies.append(b)
    return bodies


def dough_heights(c, bodies, initial: np.ndarray) -> np.ndarray:
    q = np.array([c.getJointState(b, 0)[0] for b in bodies])
    return initial.reshape(-1) + q


def dough_score(h: np.ndarray, rolled: np.ndarray, dropped: np.ndarray) -> float:
    """10 x the share of the dough's area rolled flat.  Per cell ((n,) arrays, m): its final
    height ``h``, the descent it made under rolling contact ``rolled`` and its whole descent
    ``dropped``; a cell at most H_FLAT high counts by the share of its descent that was rolled."""
    share = np.clip(rolled / np.maximum(dropped, 1e-9), 0.0, 1.0)
    return 10.0 * float(np.mean((h <= H_FLAT) * share))


class RollingContact:
    """Accumulates, per dough cell, the descent (m) it made while the tool's surface slid over
    it along x by at most SLIP_MAX: the cell moves only vertically, so that is the x velocity
    of the tool's contact point (its link's velocity plus the spin's share)."""

    def __init__(self, c, body: int, cells: list):
        self.c, self.body, self.cells = c, body, cells
        self.index = {b: k for k, b in enumerate(cells)}
        self.q = np.zeros(len(cells))       # each cell's joint position when last seen
        self.rolled = np.zeros(len(cells))

    def update(self) -> None:
        """Credit the descent of every cell the tool touched in the last step."""
        c, slip, links = self.c, {}, {}
        for cp in c.getContactPoints(bodyA=self.body):
            k = self.index.get(cp[2])
            if k is None:
                continue
            if cp[3] not in links:  # one state read per touching link, not per contact point
                links[cp[3]] = c.getLinkState(self.body, cp[3], computeLinkVelocity=1)
            st = links[cp[3]]
            r = np.subtract(cp[5], st[0])
            vx = st[6][0] + st[7][1] * r[2] - st[7][2] * r[1]
            slip[k] = min(slip.get(k, np.inf), abs(vx))
        for k, s in slip.items():
            q = c.getJointState(self.cells[k], 0)[0]
            if s <= SLIP_MAX:
                self.rolled[k] += max(0.0, self.q[k] - q)
            self.q[k] = q


def run(c, geom: ToolGeometry, rng: np.random.Generator, jitter: float = 1.0, visual=False):
    heights = rng.uniform(H_MIN, H_MAX, (N_CELLS, N_CELLS))
    rot = jitter_rotation(rng, 2.0 * jitter) @ placement(geom, TASK)
    pts = geom.vertices @ rot.T
    ac = geom.action_center @ rot.T
    half = N_CELLS * CELL_M / 2
    start_x = -half + rng.uniform(-1, 1) * 0.003 * jitter
    offset = np.array([start_x - ac[0], -ac[1] + rng.uniform(-1, 1) * 0.003 * jitter,
                       TABLE_TOP_Z + heights.max() + 0.003 - pts[:, 2].min()])
    pivot = offset + ac
    cells = build_dough(c, heights)
    tbl = table(c)
    rig = build_rig(c, geom, rot, offset,
                    [(p.JOINT_PRISMATIC, (1, 0, 0), pivot), (p.JOINT_PRISMATIC, (0, 0, 1), pivot),
                     (p.JOINT_REVOLUTE, (0, 1, 0), pivot)],
                    visual=visual, drive_masses=(DUMMY_MASS_KG, HAND_KG, DUMMY_MASS_KG))
    # (collision group masks do not work on multibody links in PyBullet 3.2.7: filter pairs)
    for b in cells:  # cells never touch the table
        c.setCollisionFilterPair(b, tbl, 0, -1, 0)
    # the table stops the tool (a joint limit: 100 N on a light tool tunnels through a box)
    c.changeDynamics(rig.body, 1, jointLowerLimit=TABLE_TOP_Z - float(offset[2] + pts[:, 2].min()),
                     jointUpperLimit=1.0)
    scene = {"rig": rig, "targets": cells}
    if visual:
        return np.nan, "", scene
    cell_ids = set(cells)
    act = np.vstack([pc for pc, o in zip(geom.pieces, geom.piece_part) if o == "action"]) @ rot.T
    end_x = half + float(act[:, 0].max() - ac[0])
    touched = False
    for step in range(int(0.5 / DT_S)):
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=0, force=200)
        c.setJointMotorControl2(rig.body, 1, p.VELOCITY_CONTROL, targetVelocity=-DESCENT_SPEED, force=200)
        c.setJointMotorControl2(rig.body, 2, p.VELOCITY_CONTROL, targetVelocity=SPIN_FREE, force=SPIN_NM)
        c.stepSimulation()
        if any(cp[2] in cell_ids for cp in c.getContactPoints(bodyA=rig.body)):
            touched = True
            break
    if not touched:
        return np.nan, "no contact", scene
    travel = end_x - start_x
    contact = RollingContact(c, rig.body, cells)
    watch = StallWatch(ADVANCE_SPEED, DT_S, c.getJointState(rig.body, 0)[0])
    for step in range(int(3 * travel / ADVANCE_SPEED / DT_S) + 1):
        c.setJointMotorControl2(rig.body, 0, p.VELOCITY_CONTROL, targetVelocity=ADVANCE_SPEED,
                                force=ADVANCE_N)
        c.setJointMotorControl2(rig.body, 1, p.VELOCITY_CONTROL, targetVelocity=-PRESS_SPEED,
                                force=PRESS_N)
        c.setJointMotorControl2(rig.body, 2, p.VELOCITY_CONTROL, targetVelocity=0,
                                force=ROLL_FRICTION_NM)
        c.stepSimulation()
        contact.update()
        x = c.getJointState(rig.body, 0)[0]
        if x >= travel:
            break
        if watch.stuck(x):
            return np.nan, "stuck", scene
    else:
        return np.nan, "timeout", scene
    check_finite(c.getLinkState(rig.body, rig.tool_links[0])[0])
    h = dough_heights(c, cells, heights)
    if not np.all(np.isfinite(h)):
        return np.nan, "unstable physics", scene
    return dough_score(h, contact.rolled, heights.reshape(-1) - h), "", scene
