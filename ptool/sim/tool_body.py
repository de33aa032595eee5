"""Build a p-tool as a PyBullet body: convex pieces with the p-tool's mass.

The ONE place that turns a p-tool into collision geometry.  A p-tool (`ptool.geometry.ptool.PTool`,
or its 21 numbers with the part kinds) has two parts, each a superquadric (convex: one convex hull,
`ptool.geometry.superquadric.superquadric_mesh`) or a superparaboloid (an OPEN bowl: a thin shell
cut into convex patches, because PyBullet collides any moving mesh as its convex hull and a single
bowl mesh would be a solid lump that holds no grains).

The tool is returned as a :class:`ToolGeometry` (pieces in the p-tool's canonical frame: grasp
centred at the origin, long axis on z), which the task worlds place (``placement.py``) and attach
to their driving rig (``world.py``).  Mass is spread over the pieces in proportion to their
volume, so the centre of mass and inertia follow the shape.

Units: metres, kilograms, radians.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from ptool.geometry.ptool import PTool, validate_vector
from ptool.geometry.superquadric import Superquadric, superquadric_mesh

SHELL_THICKNESS_M = 0.003


@dataclass(frozen=True)
class ToolGeometry:
    """Convex pieces of a p-tool in its canonical frame.

    Attributes
    ----------
    pieces : list of (m_i, 3) float64 arrays, vertices of each convex piece, m.
    piece_part : list of str, "grasp" or "action" for each piece.
    masses : (n_pieces,) float64, kg (sum = the p-tool's mass).
    ptool : PTool, the p-tool the pieces are made of.
    vertices : (sum m_i, 3) float64, every piece's vertices stacked, m.
    """

    pieces: list
    piece_part: list
    masses: np.ndarray
    ptool: PTool
    vertices: np.ndarray = field(repr=False, default=None)

    @property
    def grasp(self) -> Superquadric:
        return self.ptool.grasp

    @property
    def action(self) -> Superquadric:
        return self.ptool.action

    @property
    def action_center(self) -> np.ndarray:
        return self.ptool.action_center

    @property
    def action_axis(self) -> np.ndarray:
        return self.ptool.action_axis


# --------------------------------------------------------------------------- input
def as_ptool(ptool, grasp_kind: str = "superquadric", action_kind: str = "superquadric") -> PTool:
    """A `PTool` (checked against the p-tool bounds) from a PTool or 21 numbers and part kinds.

    Raises `PtoolError` for malformed or out-of-range input or an unknown part kind.
    """
    if isinstance(ptool, PTool):
        validate_vector(ptool.to_vector())
        return ptool
    return PTool.from_vector(ptool, grasp_kind=grasp_kind, action_kind=action_kind)


# --------------------------------------------------------------------------- surfaces
def _taper(local, part):
    a3 = part.scale[2]
    kx, ky = part.taper
    out = local.copy()
    out[:, 0] *= kx * local[:, 2] / a3 + 1.0
    out[:, 1] *= ky * local[:, 2] / a3 + 1.0
    return out


def _place(local, part):
    return local @ np.asarray(part.rotation).T + np.asarray(part.center)


def _paraboloid_local(part, r, th):
    """Superparaboloid z = a3 r^(1/e1), r in [0, 1]: apex at the part origin, opening to +z."""
    a1, a2, a3 = part.scale
    e1 = part.shape[0]
    x, y = a1 * r * np.cos(th), a2 * r * np.sin(th)
    z = a3 * r ** (1.0 / e1)
    return np.stack([x, y, z], -1)


def superparaboloid_patches(part: Superquadric, n_r: int = 3, n_th: int = 8,
                            thickness: float = SHELL_THICKNESS_M) -> list:
    """A thin open bowl as convex patches (each patch = surface points + the same points pushed
    outwards by ``thickness``), placed.  Returns a list of (m, 3) arrays."""
    patches = []
    r_edges = np.linspace(0.0, 1.0, n_r + 1)
    th_edges = np.linspace(0.0, 2 * np.pi, n_th + 1)
    for i in range(n_r):
        for j in range(n_th):
            rr = np.linspace(r_edges[i], r_edges[i + 1], 3)
            tt = np.linspace(th_edges[j], th_edges[j + 1], 3)
            R, T = np.meshgrid(rr, tt, indexing="ij")
            s = _paraboloid_local(part, R.ravel(), T.ravel())
            # outward (downward/away from the axis) offset: the bowl's outside
            nrm = np.stack([s[:, 0] / max(part.scale[0], 1e-9), s[:, 1] / max(part.scale[1], 1e-9),
                            -np.full(len(s), 1.0)], -1)
            nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
            pts = np.vstack([s, s + thickness * nrm])
            patches.append(_place(_taper(pts, part), part))
    return patches


def _hull_volume(pts) -> float:
    try:
        return float(ConvexHull(pts).volume)
    except (QhullError, ValueError):
        ext = np.ptp(pts, axis=0) + 1e-4
        return float(np.prod(ext))


def _part_pieces(part: Superquadric, n: int) -> list:
    if part.kind == "superparaboloid":
        return superparaboloid_patches(part)
    return [np.asarray(superquadric_mesh(part, n)[0], float)]


def tool_geometry(ptool, grasp_kind="superquadric", action_kind="superquadric",
                  n: int = 12) -> ToolGeometry:
    """Convex pieces and per-piece masses of a p-tool (canonical frame)."""
    pt = as_ptool(ptool, grasp_kind, action_kind)
    pieces, owner = [], []
    for name, part in (("grasp", pt.grasp), ("action", pt.action)):
        for pc in _part_pieces(part, n):
            pieces.append(np.asarray(pc, float))
            owner.append(name)
    vols = np.array([max(_hull_volume(pc), 1e-12) for pc in pieces])
    masses = pt.mass_kg * vols / vols.sum()
    return ToolGeometry(pieces, owner, masses, pt, np.vstack(pieces))
