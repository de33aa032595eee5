"""Fit a superquadric or a superparaboloid to the points of one segment.

The procedure follows the authors' (see docs REFERENCE "Superquadric and superparaboloid
fitting"), with these choices of ours:

- The segment is downsampled to at most `MAX_POINTS` points (seeded) and put in its principal
  axes frame (PCA; x = least spread, z = most spread), initial half-extents from the
  principal bounding box.
- Each kind is fitted from several starts: a superquadric with z on each principal axis (3
  starts, each fitted to all points), a superparaboloid with z on each principal axis
  pointing either way (6 starts, first fitted to a `COARSE_POINTS` subset; the best by mean
  first-order distance and the best by fit error on that subset are refitted to all points).
  The fit error alone hardly separates good fits (it is dominated by the points' spacing), so
  among the fits whose error is within `SELECT_TOLERANCE` of the lowest, the one closest to
  the points (mean first-order distance) wins.
- One model per kind, fitted by `scipy.optimize.least_squares` (trust-region-reflective,
  bounds) with an analytic Jacobian. Superquadric parameters: scale (3), shape (2), taper (2;
  tapering 0 is the plain model), centre (3) and three rotation angles about the start frame.
  A superparaboloid, as in the authors' separate paraboloid model, is not tapered (its taper
  trades off against e1 along a flat valley, so noise would make both unreliable): scale (3),
  e1, centre (3), angles (3).
- Residuals: Solina's ``r = sqrt(a1 a2 a3) (F^e1 - 1)`` for a superquadric, ``r = a3 F`` (the
  vertical distance to the bowl) for a superparaboloid, each divided by its gradient norm
  with respect to the point (the first-order distance in metres): raw residuals are biased
  towards flatter shapes when the points are noisy. First-order distances in turn underrate
  how far a point lies beyond the outline of a thin part (a blade shrinks), so a
  superquadric's raw residuals, weighted by `RADIAL_WEIGHT`, are minimised alongside.
- A segment thinner than 1 mm (a blade modelled as one sheet, even of exactly zero
  thickness) is thickened to a slab of half-thickness `MIN_HALF_THICKNESS_M` (`thickened`)
  rather than rejected. Fewer than `MIN_POINTS` points, non-finite coordinates, coincident or
  collinear points give a failed `FitResult` with the reason.
- Fit error (`fit_error`): the fitted surface is sampled with as many points as the segment;
  nearest-neighbour distances are taken both ways; each direction scores the mean of
  ``1.5 ** floor(d / 1 mm)`` (the 1 mm histogram weighted by 1.5^i, as fractions of points),
  the error is the mean of the two directions (so 1.0 means every distance is under 1 mm),
  and infinite when any distance exceeds 0.1 m.
"""
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial import cKDTree
from threadpoolctl import ThreadpoolController

from ptool.geometry.superquadric import KINDS, Superquadric, sample_superquadric, untaper

MAX_POINTS = 1000
COARSE_POINTS = 200
MAX_DIRECT_STARTS = 3
MIN_POINTS = 10
MIN_HALF_THICKNESS_M = 5e-4
MAX_FIT_DISTANCE_M = 0.1
SELECT_TOLERANCE = 1.1
RADIAL_WEIGHT = 0.3
ERROR_BIN_M = 1e-3
ERROR_BIN_WEIGHT = 1.5
MIN_SCALE_M = 1e-4
# Scale bounds relative to the start's half-extents; rotation offsets allowed about the start.
SCALE_BOUNDS_REL = (0.3, 2.0)
MAX_ANGLE_RAD = np.pi / 3
COARSE_MAX_NFEV = 40
FINE_MAX_NFEV = 100
GRADIENT_FLOOR_REL = 0.1
RIM_PERCENTILE = 99.0
EXTENT_MARGIN = 1.05
_TINY = 1e-12
_MIN_FACTOR = 0.05


@dataclass(frozen=True, eq=False)
class FitResult:
    """Outcome of fitting one segment.

    Attributes
    ----------
    sq : Superquadric or None
        The best fitted part (world frame of the input points); None when fitting was impossible.
    error : float
        Fit error of ``sq`` (see `fit_error`; 1.0 is perfect, inf when unusable).
    reason : str
        Empty when the fit is usable, otherwise why it is not.
    """

    sq: Superquadric | None
    error: float
    reason: str = ""

    @property
    def ok(self) -> bool:
        """True when the fit is usable (``reason`` is empty)."""
        return not self.reason


def principal_frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Principal axes of a point set.

    Parameters
    ----------
    points : (n, 3) float64, metres

    Returns
    -------
    center : (3,) float64, centre of the bounding box in the principal frame, world coordinates
    rotation : (3, 3) float64, proper rotation; columns are the axes of least, middle and most
        spread
    half_extents : (3,) float64, half the bounding box size along those axes, metres
    """
    mean = points.mean(axis=0)
    _, vectors = np.linalg.eigh(np.cov((points - mean).T))
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] = -vectors[:, 0]
    local = (points - mean) @ vectors
    lo, hi = local.min(axis=0), local.max(axis=0)
    return mean + vectors @ (0.5 * (lo + hi)), vectors, 0.5 * (hi - lo)


def degeneracy(points: np.ndarray) -> str:
    """Why ``points`` (n, 3) cannot be fitted, or "" when they can."""
    if points.ndim != 2 or points.shape[1] != 3:
        return f"points must have shape (n, 3), got {points.shape}"
    if len(points) < MIN_POINTS:
        return f"too few points ({len(points)} < {MIN_POINTS})"
    if not np.isfinite(points).all():
        return "points have NaN or infinite coordinates"
    _, _, half = principal_frame(points)
    if half[2] < 1e-9:
        return "all points coincide"
    if half[1] < max(1e-7, 1e-4 * half[2]):
        return "points are collinear (a line has no superquadric)"
    return ""


def thickened(points: np.ndarray) -> np.ndarray:
    """Points (n, 3) of a segment thinner than ``2 * MIN_HALF_THICKNESS_M``, made that thick.

    Each point is moved along the direction of least spread to ``+-MIN_HALF_THICKNESS_M``
    from the mid-plane, on its own side (points on the mid-plane alternate sides), so a
    blade modelled as one sheet becomes a thin slab with two faces a superquadric can fit.
    Thicker segments are returned unchanged.
    """
    center, axes, half = principal_frame(points)
    if half[0] >= MIN_HALF_THICKNESS_M:
        return points
    local = (points - center) @ axes
    side = np.sign(local[:, 0])
    flat = side == 0
    side[flat] = np.where(np.arange(flat.sum()) % 2 == 0, 1.0, -1.0)
    local[:, 0] = side * MIN_HALF_THICKNESS_M
    return local @ axes.T + center


def fit_error(sq: Superquadric, points: np.ndarray, seed: int = 0) -> float:
    """The authors' fit error of part ``sq`` to ``points`` (n, 3), metres.

    Samples ``len(points)`` points evenly over the surface, takes nearest-neighbour distances
    cloud -> surface and surface -> cloud, scores each direction as the mean of
    ``1.5 ** floor(d / 1 mm)`` and returns the mean of both (1.0 when every distance is under
    1 mm; larger is worse); inf when any distance exceeds 0.1 m.
    """
    surface = sample_superquadric(sq, len(points), seed)
    to_surface = cKDTree(surface).query(points)[0]
    to_cloud = cKDTree(points).query(surface)[0]
    if max(to_surface.max(), to_cloud.max()) > MAX_FIT_DISTANCE_M:
        return float("inf")
    score = [np.mean(ERROR_BIN_WEIGHT ** np.floor(d / ERROR_BIN_M)) for d in (to_surface, to_cloud)]
    return float(np.mean(score))


def _rotations(angles: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """Rx(a) Ry(b) Rz(c) and its three partial derivatives."""
    (ca, cb, cc), (sa, sb, sc) = np.cos(angles), np.sin(angles)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    drx = np.array([[0, 0, 0], [0, -sa, -ca], [0, ca, -sa]])
    dry = np.array([[-sb, 0, cb], [0, 0, 0], [-cb, 0, -sb]])
    drz = np.array([[-sc, -cc, 0], [cc, -sc, 0], [0, 0, 0]])
    return rx @ ry @ rz, [drx @ ry @ rz, rx @ dry @ rz, rx @ ry @ drz]


def _unpack(theta: np.ndarray, kind: str):
    if kind == "superquadric":
        return theta[0:3], theta[3:5], theta[5:7], theta[7:10], theta[10:13]
    return theta[0:3], np.array([theta[3], 1.0]), np.zeros(2), theta[4:7], theta[7:10]


def _model(theta: np.ndarray, points: np.ndarray, frame: np.ndarray, kind: str):
    """Raw residuals r (n,) at the parameter vector ``theta``, their gradient (n, 3) with
    respect to the part's centre, and a function giving their whole Jacobian (n, p).

    The part's rotation is ``frame @ Rx Ry Rz(angles)``; local coordinates are
    ``(points - centre) @ rotation``. The Jacobian is computed only when asked for: the
    optimiser needs it at the steps it accepts, about half of those it tries.
    """
    (a1, a2, a3), (e1, e2), (kx, ky), centre, angles = _unpack(theta, kind)
    offset, d_offset = _rotations(angles)
    rotation = frame @ offset
    start_local = (points - centre) @ frame
    p = start_local @ offset
    px, py, pz = p.T
    fx = np.maximum(kx * pz / a3 + 1.0, _MIN_FACTOR)
    fy = np.maximum(ky * pz / a3 + 1.0, _MIN_FACTOR)
    x, y, z = px / fx, py / fy, pz
    u, v, w = (x / a1) ** 2 + _TINY, (y / a2) ** 2 + _TINY, (z / a3) ** 2 + _TINY
    if kind == "superquadric":
        lnu, lnv, lnw = np.log(u), np.log(v), np.log(w)
        ln_a, ln_b = lnu / e2, lnv / e2
        ln_s = np.logaddexp(ln_a, ln_b)
        ln_g, ln_h = (e2 / e1) * ln_s, lnw / e1
        ln_f = np.logaddexp(ln_g, ln_h)
        s = np.sqrt(a1 * a2 * a3)
        s_fe = s * np.exp(e1 * ln_f)
        residual = s_fe - s
        g_f, h_f = np.exp(ln_g - ln_f), np.exp(ln_h - ln_f)
        a_s, b_s = np.exp(ln_a - ln_s), np.exp(ln_b - ln_s)
        dr_dx = s_fe * g_f * a_s / u * 2.0 * x / a1 ** 2
        dr_dy = s_fe * g_f * b_s / v * 2.0 * y / a2 ** 2
        dr_dz = s_fe * h_f / w * 2.0 * z / a3 ** 2

        def shape_columns():
            """d r / d (a1, a2), the direct part of d r / d a3, d r / d (e1, e2)."""
            half = 0.5 * residual
            return ([-dr_dx * x / a1 + half / a1, -dr_dy * y / a2 + half / a2],
                    -dr_dz * z / a3 + half / a3,
                    [s_fe * (ln_f - g_f * ln_s * e2 / e1 - h_f * lnw / e1),
                     s_fe * g_f * (ln_s - (a_s * lnu + b_s * lnv) / e2)])
    else:
        q = u + v
        power = np.exp(np.log(q) / (2.0 * e1))
        residual = a3 * power - z
        dr_dq = a3 * power / (2.0 * e1 * q)
        dr_dx, dr_dy = dr_dq * 2.0 * x / a1 ** 2, dr_dq * 2.0 * y / a2 ** 2
        dr_dz = -np.ones_like(z)

        def shape_columns():
            """d r / d (a1, a2), the direct part of d r / d a3, d r / d e1."""
            return ([-dr_dx * x / a1, -dr_dy * y / a2], power,
                    [-a3 * power * np.log(q) / (2.0 * e1 ** 2)])
    dr_dp = np.empty((len(points), 3))
    dr_dp[:, 0], dr_dp[:, 1] = dr_dx / fx, dr_dy / fy
    dr_dp[:, 2] = dr_dz - (dr_dx * x * kx / fx + dr_dy * y * ky / fy) / a3
    centre_jac = -dr_dp @ rotation.T

    def jacobian() -> np.ndarray:
        dr_da, dr_da3_direct, dr_de = shape_columns()
        dr_da3 = dr_da3_direct + (dr_dx * x * kx / fx + dr_dy * y * ky / fy) * pz / a3 ** 2
        dr_dk = [-dr_dx * x * pz / (fx * a3), -dr_dy * y * pz / (fy * a3)]
        columns = [*dr_da, dr_da3, *dr_de] + (dr_dk if kind == "superquadric" else [])
        jac = np.empty((len(points), len(theta)))
        jac[:, :len(columns)] = np.array(columns).T
        jac[:, -6:-3] = centre_jac
        for j, d in enumerate(d_offset):
            jac[:, len(theta) - 3 + j] = np.einsum("ij,ij->i", dr_dp, start_local @ d)
        return jac

    return residual, centre_jac, jacobian


def _distances(theta: np.ndarray, points: np.ndarray, frame: np.ndarray, kind: str,
               radial_scale: float = 0.0):
    """Signed first-order distances r / |grad_x r| (n,), metres, and a function giving their
    approximate Jacobian.

    The gradient norm is floored at `GRADIENT_FLOOR_REL` times its mean so that points near
    a superquadric's centre cannot dominate; the Jacobian treats the gradient norm as constant
    (iteratively reweighted least squares), which removes the bias of raw residuals towards
    flat surfaces under noise. With ``radial_scale`` > 0 the raw residuals times
    ``radial_scale`` follow as n more rows (2n in all): they track the distance along the ray
    from the centre, which first-order distances underrate across thin parts.
    """
    residual, centre_jac, jacobian = _model(theta, points, frame, kind)
    gradient = np.linalg.norm(centre_jac, axis=1)
    gradient = np.maximum(gradient, GRADIENT_FLOOR_REL * gradient.mean() + _TINY)
    distance = residual / gradient
    if radial_scale > 0:
        distance = np.concatenate([distance, radial_scale * residual])

    def distance_jacobian() -> np.ndarray:
        jac = jacobian()
        distance_jac = jac / gradient[:, None]
        return np.vstack([distance_jac, radial_scale * jac]) if radial_scale > 0 else distance_jac

    return distance, distance_jacobian


def surface_distance(sq: Superquadric, points: np.ndarray) -> np.ndarray:
    """First-order (Taubin) distance (n,) in metres from ``points`` (n, 3) to the part.

    ``|r| / |grad r|`` of the fitting residual r: exact on the surface, cheap, and good near
    it; what the fit minimises, and what compares fits of one kind from different starts.
    """
    return np.abs(_distances(_pack(sq), points, sq.rotation, sq.kind)[0])


def _pack(sq: Superquadric) -> np.ndarray:
    if sq.kind == "superquadric":
        return np.concatenate([sq.scale, sq.shape, sq.taper, sq.center, np.zeros(3)])
    return np.concatenate([sq.scale, sq.shape[:1], sq.center, np.zeros(3)])


def _bounds(start: Superquadric) -> tuple[np.ndarray, np.ndarray]:
    reach = start.scale.max()
    lo_scale = np.maximum(SCALE_BOUNDS_REL[0] * start.scale, MIN_SCALE_M)
    hi_scale = np.maximum(SCALE_BOUNDS_REL[1] * start.scale, 2 * MIN_SCALE_M)
    shape_taper = ([0.1, 0.1, -1.0, -1.0], [2.0, 2.0, 1.0, 1.0]) if start.kind == "superquadric" \
        else ([0.1], [2.0])
    lower = np.concatenate([lo_scale, shape_taper[0], start.center - reach,
                            np.full(3, -MAX_ANGLE_RAD)])
    upper = np.concatenate([hi_scale, shape_taper[1], start.center + reach,
                            np.full(3, MAX_ANGLE_RAD)])
    return lower, upper


def _canonical(sq: Superquadric) -> Superquadric:
    """Swap x and y (a quarter turn about z, an exact symmetry) so that a1 <= a2."""
    if sq.scale[0] <= sq.scale[1]:
        return sq
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    return replace(sq, scale=sq.scale[[1, 0, 2]], taper=sq.taper[::-1],
                   rotation=sq.rotation @ quarter)


def _solve(points: np.ndarray, start: Superquadric, max_nfev: int,
           scale_cap: np.ndarray | None = None) -> Superquadric:
    """Bounded least squares from ``start`` (see `_distances`); scale <= ``scale_cap``."""
    theta0 = _pack(start)
    lower, upper = _bounds(start)
    if scale_cap is not None:
        upper[:3] = np.maximum(np.minimum(upper[:3], scale_cap), lower[:3] * (1 + 1e-6))
    theta0 = np.clip(theta0, lower + 1e-9 * (upper - lower), upper - 1e-9 * (upper - lower))
    cache = {}

    # Raw residuals are in m^1.5 (Solina's sqrt(a1 a2 a3) factor): divide by sqrt(mean a).
    radial_scale = RADIAL_WEIGHT / np.sqrt(start.scale.mean()) if start.kind == "superquadric" else 0.0

    def fun(theta):
        distance, jacobian = _distances(theta, points, start.rotation, start.kind, radial_scale)
        cache["theta"], cache["jacobian"] = theta.copy(), jacobian
        return distance

    def jac(theta):
        if not np.array_equal(theta, cache.get("theta")):
            fun(theta)
        return cache["jacobian"]()

    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        result = least_squares(fun, theta0, jac=jac, bounds=(lower, upper), method="trf",
                               x_scale="jac", ftol=1e-8, xtol=1e-8, gtol=1e-8,
                               max_nfev=max_nfev)
    scale, shape, taper, centre, angles = _unpack(result.x, start.kind)
    u, _, vt = np.linalg.svd(start.rotation @ _rotations(angles)[0])
    return Superquadric(start.kind, scale, shape, taper, u @ vt, centre)


def fit_model(points: np.ndarray, start: Superquadric, max_nfev: int = FINE_MAX_NFEV) -> Superquadric:
    """One bounded least-squares fit of a part to ``points`` (n, 3), from ``start``.

    The fitted part has the kind of ``start``; its scale stays within `SCALE_BOUNDS_REL` of the
    start's, its axes within `MAX_ANGLE_RAD` of the start's, shape in [0.1, 2], taper in
    [-1, 1] (0 for a superparaboloid). Distances cannot tell how far a flat face or a bowl
    extends beyond its points, so a superquadric reaching more than `EXTENT_MARGIN` times as
    far as its points along an axis is refitted with that axis capped there, and a bowl's rim is put
    where its points end (`_rim_at_points`). Returns the fitted `Superquadric`, a1 <= a2.
    """
    sq = _solve(points, start, max_nfev)
    if sq.kind == "superparaboloid":
        return _canonical(_rim_at_points(sq, points))
    cap = EXTENT_MARGIN * np.abs(untaper(sq, sq.to_local(points))).max(axis=0)
    if (sq.scale > cap).any():
        sq = _solve(points, replace(sq, scale=np.minimum(sq.scale, cap)), max_nfev, cap)
    return _canonical(sq)


def _rim_at_points(sq: Superquadric, points: np.ndarray) -> Superquadric:
    """Move a bowl's rim to the height the points reach, keeping the same surface.

    The surface z = a3 r^(1/e1) is unchanged when a3 -> l a3 and (a1, a2) -> l^e1 (a1, a2),
    so residuals cannot tell where the rim is; it is put at the 99th percentile of the
    points' heights above the apex.
    """
    height = np.percentile(sq.to_local(points)[:, 2], RIM_PERCENTILE)
    if not height > MIN_SCALE_M:
        return sq
    ratio = height / sq.scale[2]
    scale = np.append(sq.scale[:2] * ratio ** sq.shape[0], height)
    return replace(sq, scale=scale)


def initial_guesses(points: np.ndarray, kind: str) -> list[Superquadric]:
    """Starting parts for ``kind`` from the principal frame of ``points`` (n, 3).

    A superquadric gets z on each principal axis (most spread first), shape (0.5, 1);
    a superparaboloid gets z on each principal axis in both directions, apex at the bounding
    box's face, depth the full extent along z, shape (0.5, 1). Half-extents are floored at
    `MIN_HALF_THICKNESS_M`.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown kind {kind!r}")
    center, axes, half = principal_frame(points)
    half = np.maximum(half, MIN_HALF_THICKNESS_M)
    # (x, y, z) axis orders with z = most, middle, least spread; all right-handed.
    orders = ((0, 1, 2), (2, 0, 1), (1, 2, 0))
    starts = []
    for order in orders:
        rotation = axes[:, order]
        scale = half[list(order)]
        if kind == "superquadric":
            starts.append(Superquadric(kind, scale, [0.5, 1.0], [0.0, 0.0], rotation, center))
            continue
        for flip in (1.0, -1.0):
            flipped = rotation * np.array([flip, 1.0, flip])
            apex = center - flipped[:, 2] * scale[2]
            starts.append(Superquadric(kind, [scale[0], scale[1], 2 * scale[2]], [0.5, 1.0],
                                       [0.0, 0.0], flipped, apex))
    return starts


@lru_cache(maxsize=1)
def _blas() -> ThreadpoolController:
    """The loaded BLAS libraries, found once (finding them costs about as much as a small fit)."""
    return ThreadpoolController()


def fit_superquadric(points: np.ndarray, kinds: tuple[str, ...] = KINDS, seed: int = 0,
                     max_points: int = MAX_POINTS) -> FitResult:
    """Fit the best part of the given ``kinds`` to a segment's ``points``.

    Parameters
    ----------
    points : (n, 3) float64, metres, any rigid placement
    kinds : kinds to try, from {"superquadric", "superparaboloid"}
    seed : int, seeds downsampling and surface sampling
    max_points : int, the segment is downsampled to at most this many points

    Returns
    -------
    FitResult
        ``.sq`` in the frame of ``points``, ``.error`` its fit error on the downsampled
        points; ``.ok`` False with a ``.reason`` for degenerate input or an unusable fit
        (never raises for bad points).
    """
    points = np.asarray(points, dtype=np.float64)
    unknown = set(kinds) - set(KINDS)
    if unknown or not kinds:
        return FitResult(None, float("inf"), f"unknown kinds {sorted(unknown)}; use {KINDS}")
    reason = degeneracy(points)
    if reason:
        return FitResult(None, float("inf"), reason)
    rng = np.random.default_rng(seed)
    if len(points) > max_points:
        points = points[rng.choice(len(points), max_points, replace=False)]
    points = thickened(points)
    coarse = points[rng.permutation(len(points))[:COARSE_POINTS]]
    fits = []
    # Multithreaded BLAS on these small matrices only contends for cores: one thread is faster.
    with _blas().limit(limits=1, user_api="blas"), np.errstate(all="ignore"):
        for kind in kinds:
            starts = initial_guesses(points, kind)
            if len(starts) > MAX_DIRECT_STARTS:
                starts = [fit_model(coarse, start, COARSE_MAX_NFEV) for start in starts]
                distance = [surface_distance(t, coarse).mean() for t in starts]
                coarse_error = [fit_error(t, coarse, seed) for t in starts]
                starts = [starts[i] for i in sorted({int(np.argmin(distance)),
                                                     int(np.argmin(coarse_error))})]
            for start in starts:
                sq = fit_model(points, start, FINE_MAX_NFEV)
                fits.append((sq, fit_error(sq, points, seed), surface_distance(sq, points).mean()))
    lowest = min((error for _, error, _ in fits if np.isfinite(error)), default=float("inf"))
    if not np.isfinite(lowest):
        return FitResult(fits[0][0], lowest, "fit error is infinite: some point is more than "
                         f"{MAX_FIT_DISTANCE_M} m from the fitted surface or vice versa")
    sq, error, _ = selected(fits, lowest)
    return FitResult(sq, error)


def selected(fits: list[tuple], lowest: float) -> tuple:
    """The one of ``fits`` (part, fit error, mean distance to the points) kept: the nearest the
    points among those whose error is finite and within `SELECT_TOLERANCE` of the ``lowest``
    (finite) one, whatever the tolerance (an infinite one keeps every usable fit)."""
    usable = [f for f in fits if np.isfinite(f[1]) and f[1] <= SELECT_TOLERANCE * lowest]
    return min(usable, key=lambda f: f[2])
