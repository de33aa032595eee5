"""Trial (stop 42, not adopted): a fit error that leaves out the fitted surface facing away
from the camera (+z), on the simulated Kinect scans of ToolWeb's rolling pins and bottles.

ToolWeb only. ``base`` assesses those scans as the kinect_candidates stage does (and checks
that it reproduces the stage's candidates), ``seen`` with `fit_error` replaced in the fitting
and extraction modules, ``nearest`` with each segment's usable fit nearest the points kept
whatever its fit error (`scripts.selection_trials.NEAREST_TOLERANCE` for
`fitting.SELECT_TOLERANCE`; stop 43, not adopted either), ``kind`` with the committed rule
choosing each segment's kind (superquadric or superparaboloid) and the nearest usable fit of
that kind kept (stop 43, not run on the folds), ``closed`` with the nearest usable fit kept
except that a segment the committed rule fits as a superquadric stays one (stop 44, not run on
the folds either; both fits are in `NEAREST_AFTER_COMMITTED`). Each then runs every candidate once in the
rolling world (trial 0) and prints each tool's best run and the roundness of its longest action
part (`scripts.scan_cross_sections`). Run from the repository root after `dvc repro`:

    PYTHONPATH=. python docs/trials/view_fit_error.py base
    PYTHONPATH=. python docs/trials/view_fit_error.py seen
    PYTHONPATH=. python docs/trials/view_fit_error.py nearest
    PYTHONPATH=. python docs/trials/view_fit_error.py kind
    PYTHONPATH=. python docs/trials/view_fit_error.py closed
"""
import sys
from concurrent.futures import ProcessPoolExecutor

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

import ptool.geometry.extraction as extraction
import ptool.geometry.fitting as fitting
from ptool.assessment.choice import check_many
from ptool.data.labels import category
from ptool.evaluation.scans import assess_clouds
from ptool.geometry.superquadric import sample_superquadric
from scripts.scan_cross_sections import AXES, longest_parts
from scripts.selection_trials import NEAREST_TOLERANCE, nearest_fits

CATEGORIES = {"rollingpin", "bottle"}

VIEW = np.array([0.0, 0.0, 1.0])
original = fitting.fit_error
fit_as_committed = fitting.fit_superquadric


def fit_error_seen(sq, points, seed=0):
    """`fitting.fit_error` without the surface samples whose outward normal faces away from
    `VIEW` (a superquadric's; a superparaboloid keeps the original)."""
    if sq.kind != "superquadric":
        return original(sq, points, seed)
    surface = sample_superquadric(sq, len(points), seed)
    # the residual's gradient with respect to the part's centre is minus the outward normal's
    centre_gradient = fitting._model(fitting._pack(sq), surface, sq.rotation, sq.kind)[1]
    seen = ~((centre_gradient @ VIEW) > 0)          # NaN gradients count as seen
    to_surface = cKDTree(surface).query(points)[0]
    to_cloud = cKDTree(points).query(surface[seen])[0] if seen.any() else np.zeros(1)
    if max(to_surface.max(), to_cloud.max()) > fitting.MAX_FIT_DISTANCE_M:
        return float("inf")
    w = fitting.ERROR_BIN_WEIGHT
    return float(np.mean([np.mean(w ** np.floor(d / fitting.ERROR_BIN_M)) for d in (to_surface, to_cloud)]))


def nearest_after(allowed):
    """A `fitting.fit_superquadric` that fits as committed, then keeps the usable fit nearest
    the points among the kinds ``allowed(committed kind, kinds)``."""
    def fit(points, kinds=fitting.KINDS, seed=0, max_points=fitting.MAX_POINTS):
        first = fit_as_committed(points, kinds, seed, max_points)
        if not first.ok:
            return first
        with nearest_fits():
            return fit_as_committed(points, allowed(first.sq.kind, kinds), seed, max_points)
    return fit


NEAREST_AFTER_COMMITTED = {
    "kind": nearest_after(lambda kind, kinds: (kind,)),
    "closed": nearest_after(lambda kind, kinds: (kind,) if kind == "superquadric" else kinds)}


def main():
    mode = sys.argv[1]
    if mode == "seen":
        fitting.fit_error = fit_error_seen
        extraction.fit_error = fit_error_seen
    elif mode == "nearest":
        fitting.SELECT_TOLERANCE = NEAREST_TOLERANCE
    elif mode in NEAREST_AFTER_COMMITTED:
        fitting.fit_superquadric = NEAREST_AFTER_COMMITTED[mode]   # segmentation reads it here
        extraction.fit_superquadric = NEAREST_AFTER_COMMITTED[mode]
    old = pd.read_parquet("data/kinect_candidates/toolweb.parquet")
    tools = sorted(old.cloud[old.cloud.map(category).isin(CATEGORIES)].unique())
    mass = old.groupby("cloud").mass_kg.first()
    clouds = {t: (f"data/kinect_candidates/clouds/{t}.ply", float(mass[t])) for t in tools}
    table, _, errors = assess_clouds(clouds, seed=0, workers=2)
    print(mode, len(table), "candidates", errors)
    if mode == "base":
        mine = old[old.cloud.isin(tools)].reset_index(drop=True)
        same = len(mine) == len(table) and np.allclose(mine[AXES].to_numpy(), table[AXES].to_numpy())
        print("base reproduces the stage's candidates:", same)
    with ProcessPoolExecutor(2) as pool:
        runs = check_many(table, "rolling_dough", 0.0, 0, pool)
    table["value"] = runs.value.to_numpy()
    out = pd.DataFrame({"best": table.groupby("cloud").value.max(),
                        "roundness": longest_parts(table, CATEGORIES).roundness,
                        "n": table.groupby("cloud").size()})
    print(out.round(3).to_string()); print(out.median().round(3).to_string())


if __name__ == "__main__":
    main()
