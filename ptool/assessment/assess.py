"""Assess a new tool for a task: its rating, and where and how a robot should hold it.

Pipeline (paper, Section V): clean the cloud (millimetres are detected and converted; very
large clouds are downsampled), build candidate segmentations (the given segments, the best
automatic segmentations, and `SEED_CUTS` seed segmentations), extract every p-tool of every
candidate, score them all with the task function, keep the best. Its part segments give the
points to grasp and the points that act; its cloud -> p-tool transform and the task frame give
the pose.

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
import warnings
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import dataclass, field
from functools import partial

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from ptool.errors import PtoolError
from ptool.geometry.extraction import (REORIENT_TOLERANCE, cloud_to_ptool, extract_ptools,
                                       fit_key, fit_segment, segment_samples)
from ptool.geometry.ptool import MASS_BOUNDS_KG, VECTOR_NAMES, PTool
from ptool.geometry.segmentation import segment_cloud
from ptool.io import Cloud, validated
from ptool.learning.calibration import ratings_from_thresholds
from ptool.learning.model_files import TaskModel, load_task_model
from ptool.paths import default_models_dir
from ptool.sim.placement import placement
from ptool.tasks import TASKS, check_task

MAX_POINTS = 20_000          # points kept for segmentation and fitting
MAX_SEGMENTATIONS = 3        # automatic segmentations tried, best first
SEED_CUTS = 10
SEED_POINTS = 800            # points a seed segmentation is fitted on (coarse alternatives)
MIN_POINTS = 10
MIN_WIDTH_M = 1e-4           # rms distance from the main axis below which the points are a line
MAX_EXTENT_M = 3.0           # a tool longer than this is in centimetres or millimetres
CM_EXTENT = 60.0             # ... in centimetres up to this many units, else millimetres


@dataclass(frozen=True, eq=False)
class Assessment:
    """The chosen p-tool of a cloud for one task, and the grasp pose it implies.

    Attributes
    ----------
    task : str
    rating : int, 1-4
    value, std : float, predicted simulation value (clipped to the task score's range) and the
        GP's predictive std (task units)
    ptool : PTool, the chosen p-tool (canonical frame)
    grasp_indices, action_indices : (k,) int, indices into the input points
    grasp_center, grasp_axis, action_center, action_direction : (3,) input-cloud coordinates
        (metres; unit axes): where to hold, along which axis, where the action part is and
        which way it faces
    quaternion : (4,) x, y, z, w: the rotation taking input-cloud coordinates to the task frame
        so that the tool is oriented as the task expects
    candidates : int, p-tools scored
    notes : tuple of str, conversions and fallbacks applied to the input
    """

    task: str
    rating: int
    value: float
    std: float
    ptool: PTool
    grasp_indices: np.ndarray
    action_indices: np.ndarray
    grasp_center: np.ndarray
    grasp_axis: np.ndarray
    action_center: np.ndarray
    action_direction: np.ndarray
    quaternion: np.ndarray
    candidates: int
    notes: tuple = field(default=())

    def part_labels(self, n: int) -> np.ndarray:
        """(n,) uint8 label of each of the n input points: 0 unused, 1 grasp, 2 action."""
        labels = np.zeros(n, dtype=np.uint8)
        labels[self.grasp_indices], labels[self.action_indices] = 1, 2
        return labels

    def to_dict(self) -> dict:
        """Every field as JSON-ready numbers and lists (SI units)."""
        return {"task": self.task, "rating": int(self.rating), "value": float(self.value),
                "std": float(self.std), "ptool": [float(v) for v in self.ptool.to_vector()],
                "ptool_kinds": [self.ptool.grasp.kind, self.ptool.action.kind],
                "grasp_indices": self.grasp_indices.tolist(),
                "action_indices": self.action_indices.tolist(),
                "grasp_center_m": self.grasp_center.tolist(), "grasp_axis": self.grasp_axis.tolist(),
                "action_center_m": self.action_center.tolist(),
                "action_direction": self.action_direction.tolist(),
                "quaternion_xyzw": self.quaternion.tolist(), "candidates": self.candidates,
                "notes": list(self.notes)}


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
               name: str = "cloud", workers: int = 1) -> Candidates:
    """All candidate p-tools of a cloud (see the module docstring), fitted in ``workers``
    processes (1: this process; the result does not depend on it)."""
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
    labelings = []
    if segments is not None:
        segments = np.asarray(segments)
        if segments.shape != (len(points),):
            raise PtoolError(f"{name}: segments has shape {segments.shape}, expected ({len(points)},)")
        labelings.append(segments[keep])
    cuts = seed_cuts(sub)
    few = np.sort(rng.permutation(len(sub))[:SEED_POINTS])
    with ProcessPoolExecutor(workers) if workers > 1 else nullcontext() as executor:
        early = _first_parts(sub[few], [labels[few] for labels in cuts], seed, executor)
        if segments is None:
            found = segment_cloud(sub, None if normals is None else normals[keep], seed=seed,
                                  executor=executor)[:MAX_SEGMENTATIONS]
            labelings += [s.labels for s in found]
            if np.isinf(found[0].threshold):
                notes.append("no automatic segmentation passed the fit-error filter; using the "
                             "best-fitting one")
        segmented = len(labelings)
        labelings += cuts
        extractions = _extractions(sub, labelings, segmented, few, mass_kg, seed, name, executor,
                                   early)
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


def _fits(point_sets: list, seed: int, executor) -> dict:
    """`extract_ptools`'s cache for segments' (m, 3) points: each distinct set fitted once,
    largest first, in ``executor`` (None: this process)."""
    unique = {fit_key(p, seed, REORIENT_TOLERANCE): p for p in point_sets}
    keys = sorted(unique, key=lambda k: -len(unique[k]))
    mapper = map if executor is None else executor.map
    return dict(zip(keys, mapper(fit_segment, [unique[k] for k in keys], [seed] * len(keys))))


def _first_parts(points: np.ndarray, cuts: list, seed: int, executor) -> dict:
    """Futures of `fit_segment` by `fit_key` for the part of each seed cut (n,) of ``points``
    (n, 3) that `extract_ptools` fits first (every cut fits it), submitted at once so that the
    pool fits them while this process segments the cloud; none without a pool."""
    if executor is None:
        return {}
    firsts = [next(iter(segment_samples(points, labels, seed).values())) for labels in cuts]
    return {fit_key(p, seed, REORIENT_TOLERANCE): executor.submit(fit_segment, p, seed)
            for p in firsts}


def _extractions(sub: np.ndarray, labelings: list, segmented: int, few: np.ndarray,
                 mass_kg: float, seed: int, name: str, executor, early: dict) -> list:
    """`extract_ptools` of each labeling of ``sub`` (m, 3): the first ``segmented`` on every
    point, a segment they share fitted once; the seed cuts on ``sub[few]``, keeping only the
    p-tools whose parts fit as well as the segmentations' worst part, their first parts
    taken from ``early`` (see `_first_parts`)."""
    samples = [segment_samples(sub, labels, seed) for labels in labelings[:segmented]]
    cache = _fits([p for s in samples for p in s.values()], seed, executor)
    found = [extract_ptools(sub, labels, mass_kg, seed=seed, name=name, cache=cache)
             for labels in labelings[:segmented]]
    worst = max((e.table[["grasp_error", "action_error"]].to_numpy().max()
                 for e in found if len(e.table)), default=np.inf)
    cut = partial(extract_ptools, mass_kg=mass_kg, seed=seed, name=name, max_error=worst,
                  cache={key: future.result() for key, future in early.items()})
    cuts = labelings[segmented:]
    mapper = map if executor is None else executor.map
    return found + list(mapper(cut, [sub[few]] * len(cuts), [labels[few] for labels in cuts]))


def choose(cands: Candidates, model: TaskModel) -> Assessment:
    """The best candidate p-tool for ``model``'s task, and its grasp pose."""
    X = cands.table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    mean = model.gp.predict(X)                 # the std of the chosen p-tool only, below
    best = int(np.argmax(mean))
    _, std = model.gp.predict(X[best:best + 1], return_std=True)
    value = float(np.clip(mean[best], *model.score_range))
    rating = ratings_from_thresholds([value], model.thresholds)
    row = cands.table.iloc[best]
    ptool = cands.ptools[best]
    labels = cands.labelings[int(row.labeling)]
    to_ptool = cloud_to_ptool(row)
    rotation, offset = to_ptool[:3, :3], to_ptool[:3, 3]
    back = rotation.T                                  # p-tool frame -> cloud frame
    to_task = placement(ptool, model.task) @ rotation
    return Assessment(
        task=model.task, rating=int(rating[0]), value=value,
        std=float(std[0]), ptool=ptool,
        grasp_indices=np.flatnonzero(labels == row.grasp_segment),
        action_indices=np.flatnonzero(labels == row.action_segment),
        grasp_center=back @ (np.zeros(3) - offset), grasp_axis=back[:, 2],
        action_center=back @ (ptool.action.center - offset),
        action_direction=back @ ptool.action_axis,
        quaternion=Rotation.from_matrix(to_task).as_quat(), candidates=len(X),
        notes=cands.notes)


def assess(cloud_or_points, mass_kg: float, task: str, segments=None, seed: int = 0,
           models=None, workers: int = 1):
    """Rate a tool for ``task`` (or every task with ``task="all"``) and give its grasp pose.

    Parameters
    ----------
    cloud_or_points : `Cloud` or (n, 3) points, metres (millimetres are detected)
    mass_kg : float, the tool's mass
    task : one of `TASKS`, or "all"
    segments : (n,) int segment ids, optional (default: the cloud's own, else automatic)
    models : folder of the task models, or a dict task -> `TaskModel` (default ``models/``)
    workers : int, processes the segments are fitted in (1: this process; the result does not
        depend on it)

    Returns
    -------
    Assessment, or a dict task -> Assessment for ``task="all"``
    """
    tasks = TASKS if task == "all" else (check_task(task),)
    if isinstance(models, dict) and not set(tasks) <= set(models):
        raise PtoolError(f"models has no entry for task(s) {sorted(set(tasks) - set(models))}")
    folder = default_models_dir() if models is None else models
    loaded = {t: folder[t] if isinstance(folder, dict) else load_task_model(t, folder)
              for t in tasks}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        cands = candidates(cloud_or_points, mass_kg, segments, seed, workers=workers)
    result = {t: choose(cands, loaded[t]) for t in tasks}
    return result if task == "all" else result[task]
