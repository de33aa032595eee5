"""P-tools: a grasp part and an action part in a canonical frame, and their 21-number vector.

Canonical frame: the grasp part is centred at the origin with its own axes (long axis z).
The vector (docs REFERENCE "The p-tool vector"; metres, radians, kilograms):

====== ==================================================================================
0-2    grasp scale a1, a2, a3
3-4    grasp shape e1, e2
5-6    grasp taper kx, ky
7-13   action scale (3), shape (2), taper (2)
14-16  action centre (the vector from grasp centre to action centre, grasp frame)
17-19  action orientation relative to the grasp frame, intrinsic Euler ZYZ (scipy "ZYZ");
       `to_vector` returns the middle angle in [-pi, 0], the range of the authors' data
20     tool mass
====== ==================================================================================

The kind of each part ("superquadric" or "superparaboloid") is not in the vector; it travels
beside it (`PTool.grasp.kind`, or the ``grasp_kind`` / ``action_kind`` of `PTool.from_vector`).
"""
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ptool.errors import PtoolError
from ptool.geometry.superquadric import Superquadric, superquadric_mesh

VECTOR_NAMES = (
    "grasp_a1_m", "grasp_a2_m", "grasp_a3_m", "grasp_e1", "grasp_e2", "grasp_kx", "grasp_ky",
    "action_a1_m", "action_a2_m", "action_a3_m", "action_e1", "action_e2", "action_kx",
    "action_ky", "vector_x_m", "vector_y_m", "vector_z_m", "euler_z1_rad", "euler_y_rad",
    "euler_z2_rad", "mass_kg",
)
# The authors' bounds for valid p-tools (REFERENCE).
GRASP_SCALE_BOUNDS_M = (1e-4, 0.5)
ACTION_SCALE_BOUNDS_M = (1e-4, 0.25)
SHAPE_BOUNDS = (0.1, 2.0)
TAPER_BOUNDS = (-1.0, 1.0)
VECTOR_BOUNDS_M = (-1.0, 1.0)
ANGLE_BOUNDS_RAD = (-np.pi, np.pi)
MASS_BOUNDS_KG = (0.001, 1.0)
_LAYOUT = ([GRASP_SCALE_BOUNDS_M] * 3 + [SHAPE_BOUNDS] * 2 + [TAPER_BOUNDS] * 2
           + [ACTION_SCALE_BOUNDS_M] * 3 + [SHAPE_BOUNDS] * 2 + [TAPER_BOUNDS] * 2
           + [VECTOR_BOUNDS_M] * 3 + [ANGLE_BOUNDS_RAD] * 3 + [MASS_BOUNDS_KG])
VECTOR_LOWER = np.array([lo for lo, _ in _LAYOUT])
VECTOR_UPPER = np.array([hi for _, hi in _LAYOUT])
# Authors' 25-number rows: the same layout with bending (k, alpha) after each part's taper.
AUTHORS_BENDING_COLUMNS = (7, 8, 16, 17)
_BOUND_TOLERANCE = 1e-9


def validate_vector(v) -> np.ndarray:
    """Check a p-tool vector and return it as (21,) float64.

    Raises `PtoolError` when ``v`` is not 21 finite numbers (with a hint for the authors'
    25-number rows) or a number lies outside `VECTOR_LOWER` .. `VECTOR_UPPER`.
    """
    try:
        v = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise PtoolError(f"a p-tool vector must be 21 numbers ({exc})") from None
    if v.size == 25:
        raise PtoolError("got 25 numbers (the authors' layout with bending): drop columns "
                         f"{', '.join(map(str, AUTHORS_BENDING_COLUMNS))} to get the 21")
    if v.size != 21:
        raise PtoolError(f"a p-tool vector has 21 numbers, got {v.size}")
    if not np.isfinite(v).all():
        raise PtoolError("the p-tool vector contains NaN or infinite numbers")
    bad = np.flatnonzero((v < VECTOR_LOWER - _BOUND_TOLERANCE) | (v > VECTOR_UPPER + _BOUND_TOLERANCE))
    if bad.size:
        i = int(bad[0])
        raise PtoolError(f"p-tool {VECTOR_NAMES[i]} = {v[i]:.6g} is outside "
                         f"[{VECTOR_LOWER[i]:.4g}, {VECTOR_UPPER[i]:.4g}]; fix it or clip it "
                         "to the bounds")
    return v


def _wrap(angle: float) -> float:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def euler_zyz(rotation: np.ndarray) -> np.ndarray:
    """Intrinsic ZYZ Euler angles (3,) of a rotation (3, 3), middle angle in [-pi, 0]."""
    with warnings.catch_warnings():  # gimbal lock is harmless: any valid split is returned
        warnings.simplefilter("ignore", UserWarning)
        a, b, c = Rotation.from_matrix(rotation).as_euler("ZYZ")
    if b > 0:  # the same rotation as (a + pi, -b, c + pi)
        a, b, c = a + np.pi, -b, c + np.pi
    return np.array([_wrap(a), b, _wrap(c)])


@dataclass(frozen=True, eq=False)
class PTool:
    """A p-tool in its canonical frame.

    Attributes
    ----------
    grasp : Superquadric
        Centred at the origin with identity rotation (its axes are the canonical axes).
    action : Superquadric
        Placed relative to the grasp part (``center`` = vector 14-16, ``rotation`` = Euler
        17-19 of the vector).
    mass_kg : float
        Tool mass, kg.

    Raises `PtoolError` when the grasp part is not in the canonical pose or the mass is not
    positive and finite.
    """

    grasp: Superquadric
    action: Superquadric
    mass_kg: float

    def __post_init__(self):
        if not (np.allclose(self.grasp.rotation, np.eye(3), atol=1e-6)
                and np.allclose(self.grasp.center, 0.0, atol=1e-9)):
            raise PtoolError("a p-tool's grasp part must be centred at the origin with the "
                             "identity rotation (the canonical frame)")
        if not (np.isfinite(self.mass_kg) and self.mass_kg > 0):
            raise PtoolError(f"p-tool mass must be a positive number of kg, got {self.mass_kg}")
        object.__setattr__(self, "mass_kg", float(self.mass_kg))

    @property
    def action_center(self) -> np.ndarray:
        """(3,) centre of the action part, canonical frame, m."""
        return np.asarray(self.action.center, float)

    @property
    def action_axis(self) -> np.ndarray:
        """(3,) unit direction the action part faces (its local +z), canonical frame."""
        return np.asarray(self.action.rotation, float)[:, 2]

    def to_vector(self) -> np.ndarray:
        """The 21 numbers (21,) float64 in the module's layout (not range-checked)."""
        g, a = self.grasp, self.action
        return np.concatenate([g.scale, g.shape, g.taper, a.scale, a.shape, a.taper,
                               a.center, euler_zyz(a.rotation), [self.mass_kg]])

    @classmethod
    def from_vector(cls, v, grasp_kind: str = "superquadric",
                    action_kind: str = "superquadric") -> "PTool":
        """Build a p-tool from 21 numbers; validated with `validate_vector` first."""
        v = validate_vector(v)
        grasp = Superquadric(grasp_kind, v[0:3], v[3:5], v[5:7])
        rotation = Rotation.from_euler("ZYZ", v[17:20]).as_matrix()
        action = Superquadric(action_kind, v[7:10], v[10:12], v[12:14], rotation, v[14:17])
        return cls(grasp, action, v[20])


@dataclass(frozen=True, eq=False)
class RenderedPTool:
    """Triangle meshes of a p-tool's two parts, canonical frame.

    Attributes
    ----------
    vertices : (m, 3) float64, metres; grasp vertices first, then action vertices
    faces : (k, 3) int64, indices into ``vertices``, counter-clockwise seen from outside
    part : (m,) int64, 0 for grasp vertices and 1 for action vertices
    kinds : (grasp kind, action kind)
    """

    vertices: np.ndarray
    faces: np.ndarray
    part: np.ndarray
    kinds: tuple[str, str]

    def part_mesh(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """(vertices (m_i, 3), faces (k_i, 3)) of part ``index`` (0 grasp, 1 action) alone."""
        keep = np.flatnonzero(self.part == index)
        faces = self.faces[np.isin(self.faces[:, 0], keep)] - keep[0]
        return self.vertices[keep], faces


def render_ptool(p: PTool, n: int = 1000) -> RenderedPTool:
    """Mesh a p-tool: each part as the convex hull of about ``n`` evenly spaced surface points.

    For looking at a p-tool or exporting it to another tool (a viewer, another simulator), in
    the p-tool's canonical frame (grasp centred at the origin, long axis z; metres). A
    superquadric part's mesh is closed and convex; a superparaboloid part's mesh is an OPEN
    bowl (the hull without the cap over its rim), which as one convex collision shape would be
    a solid lump. ptool's own worlds build their collision pieces from the same part meshes in
    `ptool.sim.tool_body.tool_geometry`, which cuts bowls into thin convex patches.

    Parameters
    ----------
    p : PTool
    n : int, approximate vertices per part

    Returns
    -------
    RenderedPTool
    """
    meshes = [superquadric_mesh(p.grasp, n), superquadric_mesh(p.action, n)]
    offset = len(meshes[0][0])
    return RenderedPTool(vertices=np.vstack([meshes[0][0], meshes[1][0]]),
                         faces=np.vstack([meshes[0][1], meshes[1][1] + offset]),
                         part=np.repeat([0, 1], [offset, len(meshes[1][0])]).astype(np.int64),
                         kinds=(p.grasp.kind, p.action.kind))

