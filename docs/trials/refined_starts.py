"""Trial (stop 45): superquadrics fitted from their coarse refinements too (ToolWeb only).

`fitting.fit_superquadric` fits a superquadric straight from its three principal-frame starts
(it has no more than `fitting.MAX_DIRECT_STARTS`), while a superparaboloid's six starts are first
fitted to 200 points and the best two refined. breadknife_1's handle (its points 148 mm long)
is fitted 80 mm long that way; refining a start's coarse fit finds a 139 mm fit with a lower
fit error. Here every ToolWeb segment (the ptools stage's sample of its points, seed 0) is
fitted as committed and with each superquadric start's coarse fit added to the starts (six
fine fits), selected by the committed rule; one row per segment: the kind, fit error and
longest half-extent of each, beside the points' longest half-extent. Run from the repository
root (about 4 minutes):

    PYTHONPATH=. python docs/trials/refined_starts.py reports/bench/trials_refined_starts.csv
"""
import inspect
import sys
from pathlib import Path

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np
import pandas as pd

import ptool.geometry.fitting as fitting
from ptool.geometry.extraction import segment_samples
from ptool.io import load_cloud

ROOT = Path(__file__).resolve().parents[2]
COARSE_PATH = """                starts = [starts[i] for i in sorted({int(np.argmin(distance)),
                                                     int(np.argmin(coarse_error))})]
"""
REFINED = """            else:
                starts = starts + [fit_model(coarse, start, COARSE_MAX_NFEV) for start in starts]
"""


def refined_fit():
    """`fitting.fit_superquadric` with each direct start's coarse fit added to its starts."""
    source = inspect.getsource(fitting.fit_superquadric)
    if COARSE_PATH not in source:
        sys.exit("refined_starts: fit_superquadric's coarse path has changed; update COARSE_PATH")
    namespace = dict(vars(fitting))
    exec(source.replace(COARSE_PATH, COARSE_PATH + REFINED), namespace)
    return namespace["fit_superquadric"]


def segment_row(cloud: str, segment: int, points: np.ndarray, fits: dict) -> dict:
    """One segment's fits (``fits``: name -> fit function), half-extents in mm."""
    row = {"cloud": cloud, "segment": segment,
           "points_long_mm": 1e3 * fitting.principal_frame(points)[2].max()}
    for name, fit in fits.items():
        result = fit(points, seed=0)
        row[f"{name}_kind"] = result.sq.kind if result.sq is not None else None
        row[f"{name}_error"] = result.error
        row[f"{name}_long_mm"] = 1e3 * result.sq.scale.max() if result.sq is not None else np.nan
    return row


def main(out: Path):
    fits = {"committed": fitting.fit_superquadric, "refined": refined_fit()}
    rows = []
    for path in sorted((ROOT / "data" / "raw" / "toolweb").glob("*.ply")):
        cloud = load_cloud(path)
        if cloud.segments is None:
            continue
        samples = segment_samples(np.asarray(cloud.points), np.asarray(cloud.segments), 0)
        rows += [segment_row(path.stem, seg, points, fits) for seg, points in samples.items()]
    table = pd.DataFrame(rows)
    table.to_csv(out, index=False)
    for name in fits:
        error = table[f"{name}_error"]
        quadric = table[table[f"{name}_kind"] == "superquadric"]
        short = (quadric[f"{name}_long_mm"] < 0.8 * quadric.points_long_mm).sum()
        print(f"{name}: {len(table)} segments, fit error mean (under 1000) "
              f"{error[error < 1e3].mean():.2f}, median {error.median():.2f}; "
              f"{len(quadric)} superquadrics, {short} shorter than 0.8 of their points")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
