"""Superquadrics and superparaboloids: the part shapes of a p-tool.

A part lives in its own *local* frame; ``rotation`` (columns = the part's x, y, z axes in the
world frame) and ``center`` place it in the world: ``world = rotation @ local + center``.

Superquadric (Solina & Bajcsy), centred on its local origin, half-extents ``scale``
(a1, a2, a3), shape exponents ``shape`` (e1 along z, e2 in the x-y cross-section)::

    F = ((x/a1)^(2/e2) + (y/a2)^(2/e2))^(e2/e1) + (z/a3)^(2/e1)      (F = 1 on the surface)

Superparaboloid (Abelha & Guerin 2017, eq. 1), an open bowl whose apex is the local origin and
whose rim is the ellipse of half-axes (a1, a2) at z = a3; only e1 is used (e2 is kept at 1)::

    F = ((x/a1)^2 + (y/a2)^2)^(1/(2 e1)) - z/a3                       (F = 0 on the surface)

Both may be linearly tapered along z by ``taper`` (kx, ky): a point (x', y', z) of the tapered
part comes from the untapered point (x, y, z) with x = x' / (kx z/a3 + 1), y likewise.
"""
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import ConvexHull

from ptool.errors import PtoolError
from ptool.io import sample_triangles

KINDS = ("superquadric", "superparaboloid")

# Smallest positive taper factor (kx z/a3 + 1): points beyond a taper's apex map far outside.
_MIN_TAPER_FACTOR = 1e-6
# Parametric samples used to place grid rows at equal arc length.
_PROFILE_SAMPLES = 513


def _as_array(value, shape: tuple, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.shape != shape:
        raise PtoolError(f"superquadric {name} must have shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        raise PtoolError(f"superquadric {name} has NaN or infinite values: {arr.tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Superquadric:
    """One part: a (tapered) superquadric or superparaboloid placed in the world.

    Attributes
    ----------
    kind : {"superquadric", "superparaboloid"}
    scale : (3,) float64, metres
        Half-extents (a1, a2, a3) for a superquadric; rim half-axes (a1, a2) and depth a3 for a
        superparaboloid.
    shape : (2,) float64
        Exponents (e1, e2), positive (p-tools use [0.1, 2]); e2 is 1 for a superparaboloid.
    taper : (2,) float64
        Linear tapering (kx, ky) along z, p-tools use [-1, 1].
    rotation : (3, 3) float64
        Proper rotation whose columns are the part's axes in the world frame.
    center : (3,) float64, metres
        World position of the local origin (the centre, or a superparaboloid's apex).

    Raises `PtoolError` on an unknown kind, wrong shapes, non-finite values, non-positive
    scale or shape, or a rotation that is not orthonormal with determinant +1.
    """

    kind: str
    scale: np.ndarray
    shape: np.ndarray
    taper: np.ndarray = field(default_factory=lambda: np.zeros(2))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        if self.kind not in KINDS:
            raise PtoolError(f"unknown part kind '{self.kind}'; use one of {', '.join(KINDS)}")
        for name, shape in (("scale", (3,)), ("shape", (2,)), ("taper", (2,)),
                            ("rotation", (3, 3)), ("center", (3,))):
            object.__setattr__(self, name, _as_array(getattr(self, name), shape, name))
        if (self.scale <= 0).any() or (self.shape <= 0).any():
            raise PtoolError(f"superquadric scale and shape must be positive, got scale "
                             f"{self.scale.tolist()} and shape {self.shape.tolist()}")
        r = self.rotation
        if not (np.allclose(r.T @ r, np.eye(3), atol=1e-6) and np.linalg.det(r) > 0):
            raise PtoolError("superquadric rotation must be a proper rotation matrix "
                             "(orthonormal columns, determinant +1)")

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """World points (n, 3) -> the part's local frame (n, 3), metres."""
        return (np.asarray(points, dtype=np.float64) - self.center) @ self.rotation

    def to_world(self, local: np.ndarray) -> np.ndarray:
        """Local points (n, 3) -> world frame (n, 3), metres."""
        return np.asarray(local, dtype=np.float64) @ self.rotation.T + self.center

    def moved(self, rotation: np.ndarray, translation: np.ndarray) -> "Superquadric":
        """The same part after the rigid motion ``x -> rotation @ x + translation``."""
        rotation = np.asarray(rotation, dtype=np.float64)
        return replace(self, rotation=rotation @ self.rotation,
                       center=rotation @ self.center + np.asarray(translation, dtype=np.float64))


def untaper(sq: Superquadric, local: np.ndarray) -> np.ndarray:
    """Undo the linear taper: local tapered points (n, 3) -> untapered points (n, 3)."""
    z = local[:, 2]
    factor = np.maximum(sq.taper[None, :] * (z / sq.scale[2])[:, None] + 1.0, _MIN_TAPER_FACTOR)
    return np.column_stack([local[:, :2] / factor, z])


def inside_outside(sq: Superquadric, points: np.ndarray) -> np.ndarray:
    """Inside-outside function F of world ``points`` (n, 3) -> (n,) float64.

    Superquadric: F < 1 inside, 1 on the surface, > 1 outside (inf far away).
    Superparaboloid: F < 0 above the bowl's surface (the side the bowl opens to), 0 on it,
    > 0 below it.
    """
    p = untaper(sq, sq.to_local(points))
    a1, a2, a3 = sq.scale
    e1, e2 = sq.shape
    with np.errstate(divide="ignore", over="ignore"):
        u, v = (p[:, 0] / a1) ** 2, (p[:, 1] / a2) ** 2
        if sq.kind == "superparaboloid":
            return (u + v) ** (1.0 / (2.0 * e1)) - p[:, 2] / a3
        w = (p[:, 2] / a3) ** 2
        return (u ** (1.0 / e2) + v ** (1.0 / e2)) ** (e2 / e1) + w ** (1.0 / e1)


def _signed_power(base: np.ndarray, exponent: float) -> np.ndarray:
    return np.sign(base) * np.abs(base) ** exponent


def _equal_arclength(t: np.ndarray, curve: np.ndarray, n: int) -> np.ndarray:
    """``n`` parameter values splitting a densely sampled curve (m, 2) into equal lengths."""
    seg = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    length = np.concatenate([[0.0], np.cumsum(seg)])
    return np.interp(np.linspace(0.0, length[-1], n), length, t)


def _surface_grid(sq: Superquadric, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray]:
    """Local surface vertices on a rows x cols grid spaced at equal arc length, and triangles.

    Rows run pole to pole (superquadric) or apex to rim (superparaboloid); columns go around
    z and wrap. Returns (rows * cols, 3) tapered local vertices and (k, 3) int64 triangles.
    """
    a1, a2, a3 = sq.scale
    e1, e2 = sq.shape
    a_xy = 0.5 * (a1 + a2)
    if sq.kind == "superquadric":
        eta = np.linspace(-np.pi / 2, np.pi / 2, _PROFILE_SAMPLES)
        profile = np.column_stack([a_xy * np.abs(np.cos(eta)) ** e1,
                                   a3 * _signed_power(np.sin(eta), e1)])
        eta = _equal_arclength(eta, profile, rows)
        radial, height = np.abs(np.cos(eta)) ** e1, a3 * _signed_power(np.sin(eta), e1)
        e_xy = e2
    else:
        r = np.linspace(0.0, 1.0, _PROFILE_SAMPLES)
        profile = np.column_stack([a_xy * r, a3 * r ** (1.0 / e1)])
        radial = _equal_arclength(r, profile, rows)
        height, e_xy = a3 * radial ** (1.0 / e1), 1.0
    omega = np.linspace(-np.pi, np.pi, _PROFILE_SAMPLES)
    ring = np.column_stack([a1 * _signed_power(np.cos(omega), e_xy),
                            a2 * _signed_power(np.sin(omega), e_xy)])
    omega = _equal_arclength(omega, ring, cols + 1)[:-1]
    cx, cy = _signed_power(np.cos(omega), e_xy), _signed_power(np.sin(omega), e_xy)
    x = a1 * radial[:, None] * cx[None, :]
    y = a2 * radial[:, None] * cy[None, :]
    z = np.broadcast_to(height[:, None], x.shape)
    factor = sq.taper[None, None, :] * (z / a3)[..., None] + 1.0
    local = np.stack([x * factor[..., 0], y * factor[..., 1], z], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols), indexing="ij")
    v00, v01 = i * cols + j, i * cols + (j + 1) % cols
    v10, v11 = v00 + cols, v01 + cols
    faces = np.concatenate([np.stack([v00, v01, v11], -1).reshape(-1, 3),
                            np.stack([v00, v11, v10], -1).reshape(-1, 3)])
    return local, faces.astype(np.int64)


def _grid_size(n: int) -> tuple[int, int]:
    rows = max(int(np.sqrt(n / 2.0)), 8)
    return rows, 2 * rows


def sample_superquadric(sq: Superquadric, n: int, seed: int = 0) -> np.ndarray:
    """``n`` points spread evenly (uniformly by area) over the part's surface, world frame.

    The surface is approximated by a fine grid of triangles spaced at equal arc length along
    the profile and around z; triangles are drawn with probability proportional to their area
    and a point is drawn uniformly inside each, so flat faces and poles are neither starved nor
    crowded.

    Parameters
    ----------
    sq : Superquadric
    n : int, number of points (>= 1)
    seed : int, seed of the random generator

    Returns
    -------
    (n, 3) float64, metres
    """
    if n < 1:
        raise PtoolError(f"number of surface samples must be positive, got {n}")
    rows, cols = _grid_size(max(2 * n, 1024))
    local, faces = _surface_grid(sq, rows, cols)
    local_pts, _ = sample_triangles(local[faces], n, np.random.default_rng(seed))
    return sq.to_world(local_pts)


def convex_hull_mesh(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex hull of (n, 3) points -> (vertices (m, 3), faces (k, 3) int64), outward normals.

    Faces are counter-clockwise seen from outside (right-hand rule gives the outward normal)
    and index only the hull's own vertices.
    """
    hull = ConvexHull(points)
    faces = hull.simplices.copy()
    tri = points[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    inward = np.einsum("ij,ij->i", normal, hull.equations[:, :3]) < 0
    faces[inward] = faces[inward][:, ::-1]
    used, faces = np.unique(faces, return_inverse=True)
    return points[used], faces.reshape(-1, 3).astype(np.int64)


def superquadric_mesh(sq: Superquadric, n: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of the part: the convex hull of about ``n`` evenly spaced surface points.

    A superquadric with exponents in (0, 2] is convex, so its hull is a closed watertight
    approximation (a strongly tapered part is approximated by its hull). A superparaboloid's
    hull has the flat cap closing the rim removed, leaving an open bowl (still the outside of
    a convex hull: a bowl with e1 > 1 is approximated by its hull).

    Parameters
    ----------
    sq : Superquadric
    n : int, approximate number of vertices (>= 32)

    Returns
    -------
    vertices : (m, 3) float64, metres, world frame
    faces : (k, 3) int64, counter-clockwise seen from outside
    """
    rows, cols = _grid_size(n)
    local, _ = _surface_grid(sq, rows, cols)
    local = np.unique(np.round(local, 12), axis=0)
    vertices, faces = convex_hull_mesh(local)
    if sq.kind == "superparaboloid":
        on_rim = vertices[:, 2] >= sq.scale[2] * (1.0 - 1e-9)
        faces = faces[~on_rim[faces].all(axis=1)]
    return sq.to_world(vertices), faces
