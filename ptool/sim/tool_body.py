"""Build a p-tool as a PyBullet body: convex pieces with the p-tool's mass.

The ONE place that turns a p-tool into collision geometry.  A p-tool is two parts (grasp and
action), each a superquadric (convex: one convex hull) or a superparaboloid (an OPEN bowl: a thin
shell cut into convex patches, because PyBullet collides any moving mesh as its convex hull and a
single bowl mesh would be a solid lump that holds no grains).

Geometry comes from the geometry module: ``ptool.ptools.PTool.from_vector`` parses a vector and
``ptool.superquadric.superquadric_mesh`` gives each superquadric part's convex hull.  Bowls are cut
into patches here (same superparaboloid formula and convention: apex at the part origin,
opening to +z).  A fallback parser/sampler (same layout and conventions) is kept for when the
geometry module cannot be imported.

The tool is returned as a :class:`ToolGeometry` (pieces in the p-tool's canonical frame: grasp
centred at the origin, long axis on z), which the task worlds place (``placement.py``) and attach
to their driving rig (``rig.py``).  Mass is spread over the pieces in proportion to their volume,
so the centre of mass and inertia follow the shape.

Units: metres, kilograms, radians.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.transform import Rotation

from ptool.errors import PtoolError

#: Bounds the authors used for valid p-tools (REFERENCE.md), as (low, high) per vector index.
BOUNDS = np.array(
    [[1e-4, 0.5]] * 3 + [[0.1, 2.0]] * 2 + [[-1.0, 1.0]] * 2          # grasp
    + [[1e-4, 0.25]] * 3 + [[0.1, 2.0]] * 2 + [[-1.0, 1.0]] * 2       # action
    + [[-1.0, 1.0]] * 3 + [[-np.pi, np.pi]] * 3 + [[0.001, 1.0]]      # vector, euler, mass
)
KINDS = ("superquadric", "superparaboloid")
SHELL_THICKNESS_M = 0.003


@dataclass(frozen=True)
class Part:
    """One part of a p-tool, placed in the canonical frame."""

    kind: str
    scale: np.ndarray      # (3,) half-extents a1, a2, a3, m
    shape: np.ndarray      # (2,) e1, e2
    taper: np.ndarray      # (2,) kx, ky
    rotation: np.ndarray   # (3, 3) part frame -> canonical frame
    center: np.ndarray     # (3,) part origin in the canonical frame, m


@dataclass(frozen=True)
class ToolGeometry:
    """Convex pieces of a p-tool in its canonical frame.

    Attributes
    ----------
    pieces : list of (m_i, 3) float64 arrays, vertices of each convex piece, m.
    piece_part : list of str, "grasp" or "action" for each piece.
    masses : (n_pieces,) float64, kg (sum = p-tool mass).
    grasp, action : Part.
    mass_kg : float.
    """

    pieces: list
    piece_part: list
    masses: np.ndarray
    grasp: Part
    action: Part
    mass_kg: float
    vertices: np.ndarray = field(repr=False, default=None)  # all vertices stacked

    @property
    def action_center(self) -> np.ndarray:
        return np.asarray(self.action.center, float)

    @property
    def action_axis(self) -> np.ndarray:
        """Direction the action part faces: its local +z axis, in the canonical frame."""
        return np.asarray(self.action.rotation, float)[:, 2]


# --------------------------------------------------------------------------- input parsing
def validate_vector(v) -> np.ndarray:
    """Return the 21-number p-tool vector as float64, or raise PtoolError."""
    try:
        v = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise PtoolError(f"a p-tool must be 21 numbers; could not read it as numbers ({exc})") from None
    if v.size == 25:
        raise PtoolError("got 25 numbers (the authors' layout with bending): drop columns "
                         "7, 8, 16, 17 to get the 21-number p-tool vector")
    if v.size != 21:
        raise PtoolError(f"a p-tool vector has 21 numbers, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise PtoolError("the p-tool vector contains NaN or infinite numbers")
    lo, hi = BOUNDS[:, 0], BOUNDS[:, 1]
    bad = np.flatnonzero((v < lo - 1e-9) | (v > hi + 1e-9))
    if bad.size:
        i = int(bad[0])
        raise PtoolError(f"p-tool number {i} = {v[i]:.6g} is outside [{lo[i]:.4g}, {hi[i]:.4g}] "
                         "(REFERENCE bounds); fix the p-tool or clip it to the bounds")
    return v


def _check_kind(kind: str) -> str:
    if kind not in KINDS:
        raise PtoolError(f"unknown part kind {kind!r}; use one of {KINDS}")
    return kind


def parts_from_vector(v, grasp_kind="superquadric", action_kind="superquadric"):
    """Parse a validated 21-vector into (grasp, action) Parts (fallback without ptool.ptools)."""
    v = validate_vector(v)
    grasp = Part(_check_kind(grasp_kind), v[0:3], v[3:5], v[5:7], np.eye(3), np.zeros(3))
    rot = Rotation.from_euler("ZYZ", v[17:20]).as_matrix()
    action = Part(_check_kind(action_kind), v[7:10], v[10:12], v[12:14], rot, v[14:17].copy())
    return grasp, action, float(v[20])


def _part_from_sq(sq) -> Part:
    return Part(str(sq.kind), np.asarray(sq.scale, float), np.asarray(sq.shape, float),
                np.asarray(sq.taper, float), np.asarray(sq.rotation, float),
                np.asarray(sq.center, float))


def coerce_ptool(ptool, grasp_kind="superquadric", action_kind="superquadric"):
    """Accept a PTool object (geometry module) or a 21-number vector; return (grasp, action, mass).

    Raises PtoolError for malformed or out-of-range input.
    """
    if hasattr(ptool, "grasp") and hasattr(ptool, "action"):
        vec = ptool.to_vector() if hasattr(ptool, "to_vector") else None
        if vec is not None:
            validate_vector(vec)
        mass = float(getattr(ptool, "mass_kg", vec[20] if vec is not None else np.nan))
        if not (np.isfinite(mass) and 0.001 - 1e-9 <= mass <= 1.0 + 1e-9):
            raise PtoolError(f"p-tool mass {mass} kg is outside [0.001, 1] kg")
        return _part_from_sq(ptool.grasp), _part_from_sq(ptool.action), mass
    v = validate_vector(ptool)
    try:  # the geometry module's p-tool when it exists (same layout and ZYZ convention)
        from ptool.ptools import PTool
    except ImportError:
        return parts_from_vector(v, grasp_kind, action_kind)
    _check_kind(grasp_kind)
    _check_kind(action_kind)
    pt = PTool.from_vector(v, grasp_kind=grasp_kind, action_kind=action_kind)
    return _part_from_sq(pt.grasp), _part_from_sq(pt.action), float(pt.mass_kg)


# --------------------------------------------------------------------------- surfaces
def _spow(x, e):
    return np.sign(x) * np.abs(x) ** e


def _taper(local, part):
    a3 = part.scale[2]
    kx, ky = part.taper
    out = local.copy()
    out[:, 0] *= kx * local[:, 2] / a3 + 1.0
    out[:, 1] *= ky * local[:, 2] / a3 + 1.0
    return out


def _place(local, part):
    return local @ np.asarray(part.rotation).T + np.asarray(part.center)


def superquadric_points(part: Part, n: int = 14) -> np.ndarray:
    """Surface samples of a (tapered) superquadric, placed; (n*2n, 3)."""
    a1, a2, a3 = part.scale
    e1, e2 = part.shape
    eta = np.linspace(-np.pi / 2, np.pi / 2, n)
    om = np.linspace(-np.pi, np.pi, 2 * n, endpoint=False)
    E, O = np.meshgrid(eta, om, indexing="ij")
    ce, se = _spow(np.cos(E), e1), _spow(np.sin(E), e1)
    local = np.stack([a1 * ce * _spow(np.cos(O), e2), a2 * ce * _spow(np.sin(O), e2), a3 * se], -1)
    local = np.unique(np.round(local.reshape(-1, 3), 9), axis=0)
    return _place(_taper(local, part), part)


def _paraboloid_local(part, r, th):
    """Superparaboloid z = a3 r^(1/e1), r in [0, 1]: apex at the part origin, opening to +z."""
    a1, a2, a3 = part.scale
    e1 = part.shape[0]
    x, y = a1 * r * np.cos(th), a2 * r * np.sin(th)
    z = a3 * r ** (1.0 / e1)
    return np.stack([x, y, z], -1)


def superparaboloid_patches(part: Part, n_r: int = 3, n_th: int = 8,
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


def _part_pieces(part: Part, n: int) -> list:
    if part.kind == "superparaboloid":
        return superparaboloid_patches(part)
    try:  # the geometry module's mesh when it exists
        from ptool.superquadric import Superquadric, superquadric_mesh  # noqa: F401

        sq = Superquadric(kind=part.kind, scale=part.scale, shape=part.shape, taper=part.taper,
                          rotation=part.rotation, center=part.center)
        verts, _ = superquadric_mesh(sq, n)
        verts = np.asarray(verts, float)
        if verts.ndim == 2 and verts.shape[1] == 3 and len(verts) >= 4:
            return [verts]
    except Exception:  # noqa: BLE001 - module absent or different: use our own sampling
        pass
    return [superquadric_points(part, n)]


def tool_geometry(ptool, grasp_kind="superquadric", action_kind="superquadric",
                  n: int = 12) -> ToolGeometry:
    """Convex pieces and per-piece masses of a p-tool (canonical frame)."""
    grasp, action, mass = coerce_ptool(ptool, grasp_kind, action_kind)
    pieces, owner = [], []
    for name, part in (("grasp", grasp), ("action", action)):
        for pc in _part_pieces(part, n):
            pieces.append(np.asarray(pc, float))
            owner.append(name)
    vols = np.array([max(_hull_volume(pc), 1e-12) for pc in pieces])
    masses = mass * vols / vols.sum()
    return ToolGeometry(pieces, owner, masses, grasp, action, mass, np.vstack(pieces))
