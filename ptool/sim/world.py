"""What every task world shares: a fresh PyBullet client, the table, and the tool rig.

The tool rig is ONE multibody: a fixed, collision-free base; a chain of driving joints (each on a
tiny collision-free link placed at the joint's pivot); then the p-tool's convex pieces, each its
own link fixed to the last driving link, each with its share of the p-tool's mass.  The worlds
drive the joints with PyBullet's motors (velocity control for imposed motions, torque control for
imposed forces and torques).  One multibody with links rather than bodies joined by constraints:
REFERENCE.md measured it about 6x faster.
"""
from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass

import numpy as np

from .tool_body import ToolGeometry

TABLE_TOP_Z = 0.78
DUMMY_MASS_KG = 1e-3
# Contact points are kept in a manifold while closer than this (PyBullet default 0.02 m):
# 2 mm halves the step time of the dough, lasagne and grain worlds (fewer speculative rows).
CONTACT_BREAKING_THRESHOLD_M = 0.002


@contextlib.contextmanager
def _quiet_stdout():
    """PyBullet writes ``pybullet build time`` (stderr) when imported and ``argv[0]=`` (stdout)
    when a client starts, at C level: silence both so they never land in notebook outputs or
    batch logs."""
    saved = []
    try:
        for fd in (1, 2):
            saved.append((fd, os.dup(fd)))
    except OSError:  # no such descriptor
        pass
    try:
        with open(os.devnull, "wb") as devnull:
            for fd, _ in saved:
                os.dup2(devnull.fileno(), fd)
            yield
    finally:
        _flush_c_stdout()  # C stdio may buffer what pybullet printed: flush it into /dev/null
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)


def _flush_c_stdout():
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


with _quiet_stdout():  # pybullet prints its build time on stdout (C level) when imported
    import pybullet as p
    from pybullet_utils import bullet_client


def new_client(dt_s: float, solver_iterations: int):
    """A fresh DIRECT-mode client with gravity, time step and solver iterations set."""
    with _quiet_stdout():
        c = bullet_client.BulletClient(p.DIRECT)
    c.setPhysicsEngineParameter(fixedTimeStep=dt_s, numSolverIterations=solver_iterations,
                                numSubSteps=0, deterministicOverlappingPairs=1,
                                contactBreakingThreshold=CONTACT_BREAKING_THRESHOLD_M)
    c.setGravity(0, 0, -9.81)
    return c


def static_box(c, half_extents, center, friction=0.5, rgba=(0.6, 0.45, 0.3, 1)) -> int:
    col = c.createCollisionShape(p.GEOM_BOX, halfExtents=list(half_extents))
    vis = c.createVisualShape(p.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba))
    b = c.createMultiBody(0, col, vis, basePosition=list(center))
    c.changeDynamics(b, -1, lateralFriction=friction)
    return b


def table(c, half=(0.6, 0.6, 0.02)) -> int:
    """The table: a static box whose top is at TABLE_TOP_Z."""
    return static_box(c, half, (0.0, 0.0, TABLE_TOP_Z - half[2]))


@dataclass
class Rig:
    body: int
    drive_joints: list       # joint index of each driving joint (chain order)
    tool_links: list         # link indices of the tool pieces
    pivots: np.ndarray       # (n_drive, 3) world position of each joint at build time


def build_rig(c, geom: ToolGeometry, rot: np.ndarray, offset, drives, friction=0.6,
              rgba=(0.25, 0.45, 0.95, 1), visual: bool = False, drive_masses=None) -> Rig:
    """Put the p-tool (rotated by ``rot``, shifted by ``offset``) on a chain of driving joints.

    Parameters
    ----------
    drives : list of (joint_type, axis (3,), pivot (3,)) in world coordinates, chain order;
        joint_type is p.JOINT_PRISMATIC or p.JOINT_REVOLUTE.
    drive_masses : (n_drive,) kg of each driving link (default DUMMY_MASS_KG each): a hand's
        mass on a link moves with everything after it.
    """
    offset = np.asarray(offset, float)
    n_drive = len(drives)
    masses, cols, viss, poss, parents, jtypes, axes = [], [], [], [], [], [], []
    prev = np.zeros(3)
    for k, (jt, axis, pivot) in enumerate(drives):
        pivot = np.asarray(pivot, float)
        masses.append(DUMMY_MASS_KG if drive_masses is None else float(drive_masses[k]))
        cols.append(-1)
        viss.append(-1)
        poss.append((pivot - prev).tolist())
        parents.append(k)  # base is 0, link k-1 is k
        jtypes.append(jt)
        axes.append(list(axis))
        prev = pivot
    last = prev
    pivots = np.array([d[2] for d in drives], float)
    for pc, m in zip(geom.pieces, geom.masses):
        w = pc @ rot.T + offset
        cen = w.mean(axis=0)
        loc = (w - cen).tolist()
        cols.append(c.createCollisionShape(p.GEOM_MESH, vertices=loc))
        if visual:
            nrm = (w - cen) / np.maximum(np.linalg.norm(w - cen, axis=1, keepdims=True), 1e-9)
            viss.append(c.createVisualShape(p.GEOM_MESH, vertices=loc, normals=nrm.tolist(),
                                            indices=_hull_indices(w - cen), rgbaColor=list(rgba)))
        else:
            viss.append(-1)
        masses.append(float(max(m, 1e-6)))
        poss.append((cen - last).tolist())
        parents.append(n_drive)  # fixed to the last driving link
        jtypes.append(p.JOINT_FIXED)
        axes.append([0, 0, 1])
    n = len(masses)
    body = c.createMultiBody(
        baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1,
        basePosition=[0, 0, 0],
        linkMasses=masses, linkCollisionShapeIndices=cols, linkVisualShapeIndices=viss,
        linkPositions=poss, linkOrientations=[[0, 0, 0, 1]] * n,
        linkInertialFramePositions=[[0, 0, 0]] * n, linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
        linkParentIndices=parents, linkJointTypes=jtypes, linkJointAxis=axes,
        useMaximalCoordinates=0)
    for j in range(n):
        c.changeDynamics(body, j, linearDamping=0, angularDamping=0, jointDamping=0,
                         lateralFriction=friction)
    drive_joints = list(range(n_drive))
    c.setJointMotorControlArray(body, drive_joints, p.VELOCITY_CONTROL,
                                targetVelocities=[0] * n_drive, forces=[0] * n_drive)
    return Rig(body, drive_joints, list(range(n_drive, n)), pivots)


def _hull_indices(pts):
    """Triangles of the convex hull of ``pts`` (centred near 0), counter-clockwise from outside."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        tri = ConvexHull(pts).simplices.copy()
    except (QhullError, ValueError):
        return [0, 1, 2] if len(pts) >= 3 else [0, 0, 0]
    a, b, c = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), (a + b + c) / 3 - pts.mean(0)) < 0
    tri[inward] = tri[inward][:, ::-1]
    return tri.reshape(-1).tolist()


def in_contact(c, a: int, b: int) -> bool:
    return len(c.getContactPoints(bodyA=a, bodyB=b)) > 0


class StallWatch:
    """Tells when a driven joint has stopped advancing: moved less than 10 % of its speed in
    every step for ``limit_s`` seconds (the tool is stuck in the target)."""

    def __init__(self, speed_m_s: float, dt_s: float, x0_m: float, limit_s: float = 0.3):
        self.min_step, self.limit, self.dt = 0.1 * speed_m_s * dt_s, limit_s, dt_s
        self.x, self.steps = x0_m, 0

    def stuck(self, x_m: float) -> bool:
        """Record the joint's new position; True once it has stalled for ``limit_s``."""
        self.steps = self.steps + 1 if x_m - self.x < self.min_step else 0
        self.x = x_m
        return self.steps * self.dt >= self.limit


class Unstable(Exception):
    """The physics blew up (NaN or bodies flung far away)."""


def check_finite(positions, limit_m: float = 5.0) -> None:
    """Raise Unstable when any position is NaN or further than ``limit_m`` from the origin."""
    a = np.asarray(positions, float)
    if not np.all(np.isfinite(a)) or np.any(np.abs(a) > limit_m):
        raise Unstable("unstable physics: a body left the world or became NaN")

