"""Every candidate p-tool of a new tool's cloud (paper, Section V): what the task function
chooses from.

Clean the cloud (millimetres are detected and converted; very large clouds are downsampled),
build candidate segmentations (the given segments, the best automatic segmentations, and
`SEED_CUTS` seed segmentations), and extract every p-tool of every candidate segmentation.

Departure from the authors: their 10 seeds are fits constrained to +-20 % of the task's ideal
p-tool grown around seed points. Here each of the `SEED_CUTS` seeds is a plane across the
cloud's main axis (at evenly spaced quantiles) splitting it into a grasp side and an action
side, both fitted freely; the ideal p-tool is kept in the model file for reference. This gives
the same benefit (p-tools for clouds the segmenter cuts badly, or not at all) with no
task-specific fitting. A seed p-tool is kept only when both its parts fit at least as well as
the worst part of the segmentations' p-tools, so a cut through a head does not become a
"handle" (a cut stops being fitted once one of its parts fits worse).

Speed (the candidates are the same whatever the number of processes): the fits run in a
pool of ``workers`` processes, first the part of each seed cut that is always fitted (while
this process builds the supervoxels), then the sweep's segments, the segmentations' segments
(one shared by several segmentations fitted once), and the rest of the seed cuts, a cut
given up once one of its parts fits too badly to be kept.
"""
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass
from functools import partial

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ptool.errors import PtoolError
from ptool.assessment.completion import complete_segments, unit_view
from ptool.geometry.extraction import (REORIENT_TOLERANCE, extract_ptools, fit_key,
                                       fit_segment, segment_samples)
from ptool.geometry.ptool import MASS_BOUNDS_KG
from ptool.geometry.segmentation import estimate_normals, segment_cloud
from ptool.io import Cloud, validated

MAX_POINTS = 20_000          # points kept for segmentation and fitting
MAX_SEGMENTATIONS = 3        # automatic segmentations tried, best first
SEED_CUTS = 10
SEED_POINTS = 800            # points a seed segmentation is fitted on (coarse alternatives)
MIN_POINTS = 10
MIN_WIDTH_M = 1e-4           # rms distance from the main axis below which the points are a line
MAX_EXTENT_M = 3.0           # a tool longer than this is in centimetres or millimetres
CM_EXTENT = 60.0             # ... in centimetres up to this many units, else millimetres


@dataclass(frozen=True, eq=False)
class Candidates:
    """Every p-tool of a cloud: the table (`extraction.TABLE_COLUMNS` + ``labeling``), the
    point labels of each candidate segmentation on the input points, and input notes."""

    table: pd.DataFrame
    ptools: tuple
    labelings: list
    points: np.ndarray
    notes: tuple


def clean_points(cloud_or_points, name: str = "cloud") -> tuple[np.ndarray, list[str]]:
    """Validated (n, 3) points in metres, and notes on any conversion applied."""
    points = cloud_or_points.points if isinstance(cloud_or_points, Cloud) else cloud_or_points
    points = validated(Cloud(np.asarray(points, dtype=np.float64)), name).points
    if len(points) < MIN_POINTS:
        raise PtoolError(f"{name}: {len(points)} points; a tool needs at least {MIN_POINTS}")
    extent = float(np.ptp(points, axis=0).max())
    if extent < 1e-4:
        raise PtoolError(f"{name}: all points coincide (extent {extent:.2g} m); not a tool")
    notes = []
    if extent > MAX_EXTENT_M:
        if extent / 1000 > MAX_EXTENT_M:
            raise PtoolError(f"{name}: the cloud is {extent:.3g} units long, too large even in "
                             "millimetres; give coordinates in metres")
        unit, factor = ("centimetres", 100.0) if extent <= CM_EXTENT else ("millimetres", 1000.0)
        points = points / factor
        notes.append(f"coordinates look like {unit} (extent {extent:.4g}); divided by {factor:g}")
    across = np.linalg.svd(points - points.mean(0), compute_uv=False)[1] / np.sqrt(len(points))
    if across < MIN_WIDTH_M:  # a sheet is a tool (see segmentation.orient_away); a line is not
        raise PtoolError(f"{name}: all points lie on one line ({across:.2g} m across it); a tool "
                         "needs some width: give a scan of its surface")
    return points, notes


def check_mass(mass_kg: float) -> float:
    """The mass as float, or `PtoolError` when it is outside the p-tools' range."""
    lo, hi = MASS_BOUNDS_KG
    if not (np.isfinite(mass_kg) and lo <= mass_kg <= hi):
        raise PtoolError(f"mass {mass_kg} kg is outside [{lo}, {hi}] kg, the range of the "
                         "training tools; give the tool's mass in kilograms")
    return float(mass_kg)


def seed_cuts(points: np.ndarray, n: int = SEED_CUTS) -> list[np.ndarray]:
    """``n`` two-segment labelings (n,) of ``points``: planes across the main axis."""
    centred = points - points.mean(axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    along = centred @ axis
    cuts = np.quantile(along, np.linspace(0.1, 0.9, n))
    return [(along > c).astype(np.int64) for c in cuts]


def candidates(cloud_or_points, mass_kg: float, segments=None, seed: int = 0,
               name: str = "cloud", workers: int = 1, view=None) -> Candidates:
    """All candidate p-tools of a cloud (see the module docstring), fitted in ``workers``
    processes (1: this process; the result does not depend on it). ``view``: for a
    one-sided scan, the (3,) direction from the tool towards the camera; each segment that
    bulges towards it is completed by its mirror image before it is fitted
    (`ptool.assessment.completion`; normals are estimated when the cloud has none)."""
    points, notes = clean_points(cloud_or_points, name)
    normals = None
    if isinstance(cloud_or_points, Cloud):
        segments = cloud_or_points.segments if segments is None else segments
        normals = cloud_or_points.normals
    mass_kg = check_mass(mass_kg)
    rng = np.random.default_rng(seed)
    keep = np.sort(rng.choice(len(points), MAX_POINTS, replace=False)) \
        if len(points) > MAX_POINTS else np.arange(len(points))
    if len(keep) < len(points):
        notes.append(f"downsampled {len(points)} points to {len(keep)} for fitting")
    sub = points[keep]
    complete = _completion(sub, None if normals is None else normals[keep], view)
    labelings = []
    if segments is not None:
        segments = np.asarray(segments)
        if segments.shape != (len(points),):
            raise PtoolError(f"{name}: segments has shape {segments.shape}, expected ({len(points)},)")
        labelings.append(segments[keep])
    cuts = seed_cuts(sub)
    few = np.sort(rng.permutation(len(sub))[:SEED_POINTS])
    seeded = [complete(sub[few], labels[few], few) for labels in cuts]
    with ProcessPoolExecutor(workers) if workers > 1 else nullcontext() as executor:
        early = _first_parts(seeded, seed, executor)
        if segments is None:
            found = segment_cloud(sub, None if normals is None else normals[keep], seed=seed,
                                  executor=executor)[:MAX_SEGMENTATIONS]
            labelings += [s.labels for s in found]
            if np.isinf(found[0].threshold):
                notes.append("no automatic segmentation passed the fit-error filter; using the "
                             "best-fitting one")
        segmented = len(labelings)
        labelings += cuts
        extractions = _extractions(sub, labelings[:segmented], seeded, mass_kg, seed, name,
                                   executor, early, complete)
    tables = [e.table.assign(labeling=k) for k, e in enumerate(extractions) if len(e.table)]
    if not tables:
        raise PtoolError(f"{name}: no segment of the cloud could be fitted; is it a tool scan?")
    table = pd.concat(tables, ignore_index=True)
    nearest = cKDTree(sub).query(points)[1]
    full = [labels[nearest] for labels in labelings]
    if segments is not None:
        full[0] = segments                       # the user's own segments, point for point
    return Candidates(table, tuple(p for e in extractions for p in e.ptools), full, points,
                      tuple(notes))


def _completion(points: np.ndarray, normals, view):
    """The function (points (m, 3), labels (m,), rows (m,) of ``points``) -> (points,
    labels) that `_extractions` fits: `complete_segments` when ``view`` is given, else the
    points and labels as they are."""
    if view is None:
        return lambda sub, labels, rows: (sub, labels)
    view = unit_view(view)
    normals = estimate_normals(points) if normals is None else normals
    return lambda sub, labels, rows: complete_segments(sub, normals[rows], labels, view)


def _fits(point_sets: list, seed: int, executor) -> dict:
    """`extract_ptools`'s cache for segments' (m, 3) points: each distinct set fitted once,
    largest first, in ``executor`` (None: this process)."""
    unique = {fit_key(p, seed, REORIENT_TOLERANCE): p for p in point_sets}
    keys = sorted(unique, key=lambda k: -len(unique[k]))
    mapper = map if executor is None else executor.map
    return dict(zip(keys, mapper(fit_segment, [unique[k] for k in keys], [seed] * len(keys))))


def _first_parts(seeded: list, seed: int, executor) -> dict:
    """Futures of `fit_segment` by `fit_key` for the part of each seed cut's (points (n, 3),
    labels (n,)) that `extract_ptools` fits first (every cut fits it), submitted at once so
    that the pool fits them while this process segments the cloud; none without a pool."""
    if executor is None:
        return {}
    firsts = [next(iter(segment_samples(points, labels, seed).values()))
              for points, labels in seeded]
    return {fit_key(p, seed, REORIENT_TOLERANCE): executor.submit(fit_segment, p, seed)
            for p in firsts}


def _extractions(sub: np.ndarray, segmentations: list, seeded: list, mass_kg: float, seed: int,
                 name: str, executor, early: dict, complete) -> list:
    """`extract_ptools` of each segmentation (m,) of ``sub`` (m, 3), as ``complete`` gives it
    (see `_completion`), a segment they share fitted once; then of each seed cut's (points,
    labels) in ``seeded``, keeping only the p-tools whose parts fit as well as the
    segmentations' worst part, their first parts taken from ``early`` (see `_first_parts`)."""
    every = np.arange(len(sub))
    whole = [complete(sub, labels, every) for labels in segmentations]
    samples = [segment_samples(points, labels, seed) for points, labels in whole]
    cache = _fits([p for s in samples for p in s.values()], seed, executor)
    found = [extract_ptools(points, labels, mass_kg, seed=seed, name=name, cache=cache)
             for points, labels in whole]
    worst = max((e.table[["grasp_error", "action_error"]].to_numpy().max()
                 for e in found if len(e.table)), default=np.inf)
    cut = partial(extract_ptools, mass_kg=mass_kg, seed=seed, name=name, max_error=worst,
                  cache={key: future.result() for key, future in early.items()})
    mapper = map if executor is None else executor.map
    return found + list(mapper(cut, *zip(*seeded)))
