"""Extract p-tools from a segmented point cloud.

Every segment is fitted with `fit_superquadric`. Every ordered pair of usable segments gives
p-tools with the first as grasp part and the second as action part; a cloud with a single
usable segment gives one p-tool whose two parts are that segment (as the authors do).

Alternative orientations of the action part (`REORIENTATIONS`): its frame is turned by 90 or
180 degrees so that each of its axes in turn, either way round, becomes its z axis; scales are
permuted with the axes (and the taper negated when z is reversed). Shape and taper are kept, so
an alternative describes the same part only when the part is symmetric enough; it is kept when
its fit error on the segment is at most ``reorient_tolerance`` times the part's own fit error.

Canonical frame of a p-tool: the grasp part's frame, turned half a turn about its x axis when
that puts the action part's centre on the +z side (superquadric grasps only: the turn is a
symmetry once the taper is negated) and then half a turn about z when that puts it on the +x
side (an exact symmetry). The rigid transform from the cloud frame to this frame is kept with
each p-tool (``cloud_to_ptool``) so a grasp pose found in the p-tool frame maps back onto the
input points.

Scales beyond the p-tool bounds (parts larger than 0.5 m grasp / 0.25 m action half-extent)
are clipped to the bounds; such rows are flagged ``clipped``.
"""
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from itertools import permutations

import numpy as np
import pandas as pd

from ptool.errors import PtoolError
from ptool.geometry.fitting import MAX_POINTS, FitResult, fit_error, fit_superquadric, thickened
from ptool.geometry.ptool import MASS_BOUNDS_KG, VECTOR_LOWER, VECTOR_NAMES, VECTOR_UPPER, PTool
from ptool.geometry.superquadric import Superquadric

# Calibrated on ToolWeb to about the authors' count: 1589 p-tools from the 116 clouds (theirs:
# 1564; reports/bench/fitting.json).
REORIENT_TOLERANCE = 2.0
# (name, Q): the alternative part has rotation R @ Q; Q's columns are its axes in the old frame.
REORIENTATIONS = (
    ("z+", np.eye(3)),
    ("z-", np.diag([1.0, -1.0, -1.0])),
    ("x+", np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])),
    ("x-", np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])),
    ("y+", np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])),
    ("y-", np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])),
)
TRANSFORM_COLUMNS = tuple(f"cloud_to_ptool_{i}{j}" for i in range(3) for j in range(4))
TABLE_COLUMNS = (("cloud", "ptool_index", "grasp_segment", "action_segment", "reorientation",
                  "grasp_kind", "action_kind", "grasp_error", "action_error",
                  "action_reoriented_error", "clipped") + VECTOR_NAMES + TRANSFORM_COLUMNS)
FAILURE_COLUMNS = ("cloud", "segment", "n_points", "reason")


@dataclass(frozen=True, eq=False)
class Extraction:
    """P-tools of one cloud.

    Attributes
    ----------
    table : DataFrame, one row per p-tool, columns `TABLE_COLUMNS`: provenance (cloud name,
        grasp and action segment ids, re-orientation name, the fit errors of both parts and
        of the re-oriented action part, whether scales were clipped), the 21 numbers named
        `VECTOR_NAMES`, and the 3 x 4 rigid transform cloud -> p-tool frame (row-major;
        ``p_ptool = T[:, :3] @ p_cloud + T[:, 3]``, see `cloud_to_ptool`)
    ptools : tuple of PTool, in the rows' order
    fits : dict segment id -> FitResult (cloud frame)
    failures : DataFrame, columns `FAILURE_COLUMNS`, one row per segment that could not be used
    """

    table: pd.DataFrame
    ptools: tuple
    fits: dict
    failures: pd.DataFrame


def cloud_to_ptool(row) -> np.ndarray:
    """The (4, 4) homogeneous transform cloud frame -> p-tool frame of one table row."""
    matrix = np.eye(4)
    matrix[:3] = np.asarray([row[c] for c in TRANSFORM_COLUMNS], dtype=np.float64).reshape(3, 4)
    return matrix


def reoriented(sq: Superquadric, q: np.ndarray) -> Superquadric:
    """Part ``sq`` re-expressed in the frame ``sq.rotation @ q`` (q a signed permutation).

    Scales follow the axes; the taper is kept when z keeps its axis (negated when it flips)
    and zeroed when z moves to another axis.
    """
    axis = np.abs(q).argmax(axis=0)
    if axis[2] == 2:
        taper = sq.taper * q[2, 2]
    else:
        taper = np.zeros(2)
    return replace(sq, scale=sq.scale[axis], taper=taper, rotation=sq.rotation @ q)


def _grasp_frame(grasp: Superquadric, action_center: np.ndarray) -> Superquadric:
    """The grasp part turned by exact symmetries so the action centre has z >= 0, x >= 0."""
    local = grasp.to_local(action_center[None])[0]
    if grasp.kind == "superquadric" and local[2] < 0:
        grasp = replace(grasp, rotation=grasp.rotation @ np.diag([1.0, -1.0, -1.0]),
                        taper=-grasp.taper)
        local = local * np.array([1.0, -1.0, -1.0])
    if local[0] < 0:
        grasp = replace(grasp, rotation=grasp.rotation @ np.diag([-1.0, -1.0, 1.0]))
    return grasp


def _clip_scale(sq: Superquadric, bounds: tuple) -> tuple[Superquadric, bool]:
    scale = np.clip(sq.scale, *bounds)
    return replace(sq, scale=scale), bool((scale != sq.scale).any())


def _points_and_segments(cloud, segments) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(cloud, "points"):
        points = cloud.points
        segments = getattr(cloud, "segments", None) if segments is None else segments
    else:
        points = cloud
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise PtoolError(f"a cloud's points must have shape (n, 3) with n > 0, got {points.shape}")
    segments = np.zeros(len(points), np.int64) if segments is None else np.asarray(segments)
    if segments.shape != (len(points),):
        raise PtoolError(f"segments must hold one id per point: {segments.shape} for "
                         f"{len(points)} points")
    return points, segments


def segment_samples(points: np.ndarray, segments: np.ndarray, seed: int = 0) -> dict:
    """Segment id -> the (m, 3) points it is fitted on: at most `MAX_POINTS` of its points,
    drawn (seeded) in order of segment id."""
    rng = np.random.default_rng(seed)
    samples = {}
    for segment in np.unique(segments):
        seg_points = points[segments == segment]
        if len(seg_points) > MAX_POINTS:
            seg_points = seg_points[rng.choice(len(seg_points), MAX_POINTS, replace=False)]
        samples[segment.item()] = seg_points
    return samples


def fit_segment(points: np.ndarray, seed: int = 0,
                tolerance: float = REORIENT_TOLERANCE) -> tuple[FitResult, list]:
    """The fit of one segment's (m, 3) points and its accepted re-orientations
    (see `extract_ptools`; none when the fit is unusable)."""
    fit = fit_superquadric(points, seed=seed)
    return fit, (_alternatives(fit, thickened(points), seed, tolerance) if fit.ok else [])


def fit_key(points: np.ndarray, seed: int, tolerance: float) -> tuple:
    """The key of `fit_segment`'s result in an `extract_ptools` cache: the points' exact bytes."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    return points.shape, points.tobytes(), seed, tolerance


def _cached_fit(points: np.ndarray, seed: int, tolerance: float, cache: dict | None) -> tuple:
    if cache is None:
        return fit_segment(points, seed, tolerance)
    key = fit_key(points, seed, tolerance)
    if key not in cache:
        cache[key] = fit_segment(points, seed, tolerance)
    return cache[key]


def _hopeless(fits: dict, remaining: int, max_error: float) -> bool:
    """True when no p-tool can have both parts within ``max_error`` whatever the ``remaining``
    segments' fits: one usable part fits worse, and fewer than two parts could fit better."""
    usable = [f.error for f in fits.values() if f.ok]
    good = sum(e <= max_error for e in usable)
    return len(usable) > good and good + remaining < 2


def extract_ptools(cloud, segments=None, mass_kg: float = 0.1, seed: int = 0, name: str = "",
                   reorient_tolerance: float = REORIENT_TOLERANCE, max_error: float = np.inf,
                   cache: dict | None = None) -> Extraction:
    """All p-tools of a segmented cloud.

    Parameters
    ----------
    cloud : (n, 3) float64 points in metres, or an object with ``.points`` (n, 3) and
        ``.segments`` (n,) (such as `ptool.io.Cloud`)
    segments : (n,) int segment id per point; default ``cloud.segments``, or one segment
    mass_kg : float, tool mass in kg, within `MASS_BOUNDS_KG`
    seed : int, seeds the fits' downsampling and surface sampling
    name : str, the cloud's name in the tables
    reorient_tolerance : float, keep an alternative orientation of the action part when its
        fit error is at most this times the part's fit error
    max_error : float, only p-tools whose two parts both have a fit error at most this are
        made; segments are fitted in id order and fitting stops as soon as none can be (the
        table is then empty and ``fits`` holds the segments fitted so far)
    cache : dict or None, `fit_segment` results by `fit_key`, read and filled: share one
        between calls on clouds whose segments repeat (the same points give the same fit)

    Returns
    -------
    Extraction
        Segments that cannot be fitted are listed in ``failures`` and skipped; raises
        `PtoolError` only for a malformed cloud or mass.
    """
    points, segments = _points_and_segments(cloud, segments)
    if not (np.isfinite(mass_kg) and MASS_BOUNDS_KG[0] <= mass_kg <= MASS_BOUNDS_KG[1]):
        raise PtoolError(f"{name or 'cloud'}: mass {mass_kg} kg is outside "
                         f"[{MASS_BOUNDS_KG[0]}, {MASS_BOUNDS_KG[1]}] kg, the range p-tools cover")
    samples = segment_samples(points, segments, seed)
    fits, alternatives, failures = {}, {}, []
    for done, (segment, seg_points) in enumerate(samples.items(), start=1):
        fit, alternatives[segment] = _cached_fit(seg_points, seed, reorient_tolerance, cache)
        fits[segment] = fit
        if not fit.ok:
            failures.append((name, segment, int((segments == segment).sum()), fit.reason))
        if _hopeless(fits, len(samples) - done, max_error):
            alternatives = {}
            break
    usable = [s for s in alternatives if fits[s].ok]
    pairs = list(permutations(usable, 2)) or [(s, s) for s in usable]
    rows, ptools = [], []
    for grasp_id, action_id in pairs:
        if max(fits[grasp_id].error, fits[action_id].error) > max_error:
            continue
        choices = alternatives[action_id] if grasp_id != action_id else alternatives[action_id][:1]
        for label, action, action_error in choices:
            row, ptool = _ptool_row(fits[grasp_id], action, mass_kg)
            row.update(cloud=name, ptool_index=len(rows), grasp_segment=grasp_id,
                       action_segment=action_id, reorientation=label,
                       grasp_error=fits[grasp_id].error, action_error=fits[action_id].error,
                       action_reoriented_error=action_error)
            rows.append(row)
            ptools.append(ptool)
    table = pd.DataFrame(rows, columns=list(TABLE_COLUMNS))
    return Extraction(table, tuple(ptools), fits, pd.DataFrame(failures, columns=list(FAILURE_COLUMNS)))


def _alternatives(fit: FitResult, points: np.ndarray, seed: int,
                  tolerance: float) -> list[tuple[str, Superquadric, float]]:
    """(name, re-oriented part, its fit error) for each accepted re-orientation."""
    kept = []
    for label, q in REORIENTATIONS:
        sq = reoriented(fit.sq, q)
        error = fit.error if label == "z+" else fit_error(sq, points, seed)
        if error <= tolerance * fit.error:
            kept.append((label, sq, error))
    return kept


def _ptool_row(grasp_fit: FitResult, action: Superquadric, mass_kg: float) -> tuple[dict, PTool]:
    """The p-tool of a grasp fit and a (re-oriented) action part, and its table row."""
    grasp = _grasp_frame(grasp_fit.sq, action.center)
    rotation = grasp.rotation.T
    translation = -rotation @ grasp.center
    canonical_grasp = replace(grasp, rotation=np.eye(3), center=np.zeros(3))
    canonical_action = action.moved(rotation, translation)
    canonical_grasp, clipped_g = _clip_scale(canonical_grasp, (VECTOR_LOWER[0], VECTOR_UPPER[0]))
    canonical_action, clipped_a = _clip_scale(canonical_action, (VECTOR_LOWER[7], VECTOR_UPPER[7]))
    ptool = PTool(canonical_grasp, canonical_action, mass_kg)
    row = dict(zip(VECTOR_NAMES, ptool.to_vector()))
    row.update(zip(TRANSFORM_COLUMNS, np.column_stack([rotation, translation]).ravel()))
    row.update(grasp_kind=grasp.kind, action_kind=action.kind, clipped=clipped_g or clipped_a)
    return row, ptool


def _extract_one(item: tuple) -> tuple[pd.DataFrame, pd.DataFrame]:
    from threadpoolctl import threadpool_limits

    name, points, segments, mass_kg, seed, tolerance = item
    with threadpool_limits(1, user_api="blas"):
        try:
            result = extract_ptools(points, segments, mass_kg, seed, name, tolerance)
        except PtoolError as exc:
            return (pd.DataFrame(columns=list(TABLE_COLUMNS)),
                    pd.DataFrame([(name, -1, len(points), str(exc))], columns=list(FAILURE_COLUMNS)))
    return result.table, result.failures


def extract_all(clouds, seed: int = 0, max_workers: int = 2,
                reorient_tolerance: float = REORIENT_TOLERANCE) -> tuple[pd.DataFrame, pd.DataFrame]:
    """P-tools of many clouds, in up to ``max_workers`` processes.

    Parameters
    ----------
    clouds : iterable of (name, points (n, 3) metres, segments (n,) or None, mass_kg)
    seed : int, the same seed for every cloud (results do not depend on the worker count)
    max_workers : int, processes (1 runs in this process)
    reorient_tolerance : float, see `extract_ptools`

    Returns
    -------
    table : DataFrame, every cloud's p-tool rows (`TABLE_COLUMNS`), in input order
    failures : DataFrame (`FAILURE_COLUMNS`): unusable segments, and whole clouds rejected
        (segment -1) with the reason, e.g. a mass outside the bounds
    """
    items = [(name, np.asarray(points, np.float64), segments, float(mass), seed, reorient_tolerance)
             for name, points, segments, mass in clouds]
    if max_workers <= 1 or len(items) <= 1:
        results = [_extract_one(item) for item in items]
    else:
        with ProcessPoolExecutor(max_workers=max_workers) as pool:
            results = list(pool.map(_extract_one, items))
    tables = [t for t, _ in results if len(t)]
    failures = [f for _, f in results if len(f)]
    table = (pd.concat(tables, ignore_index=True) if tables
             else pd.DataFrame(columns=list(TABLE_COLUMNS)))
    failed = (pd.concat(failures, ignore_index=True) if failures
              else pd.DataFrame(columns=list(FAILURE_COLUMNS)))
    return table, failed
