"""Trial (stop 42): how round `fit_superquadric` fits a cylinder seen from one side.

A synthetic body like a rolling pin's (radius 3 cm, 20 cm long, 3000 points, seeded): its top
half (what a camera above it sees) or the whole of it, with Gaussian noise of 1, 2 and 3 mm per
coordinate. Each is fitted as a superquadric and the fit's roundness printed (its shortest
semi-axis over its middle one; 1 is round), by the fitting as it is (``as is``) and by four
changes patched in: scale bounds up to 4 times the start's half-extents (``bounds x4``), extra
starts whose two shorter half-extents are equal (``round starts``), both of those with a
fit error that leaves out the surface facing away from the camera above
(`view_fit_error.fit_error_seen`, ``round starts + seen``), and the usable fit nearest the
points kept whatever its fit error (``nearest``: stop 43's
`scripts.selection_trials.NEAREST_TOLERANCE` for `fitting.SELECT_TOLERANCE`). Run from the repository root:

    PYTHONPATH=. python docs/trials/half_cylinder_fits.py
"""
import sys
from dataclasses import replace
from pathlib import Path

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import numpy as np

import ptool.geometry.fitting as fitting

from scripts.scan_cross_sections import rounded_axes
from scripts.selection_trials import NEAREST_TOLERANCE

sys.path.insert(0, str(Path(__file__).parent))
from view_fit_error import fit_error_seen  # noqa: E402

RADIUS_M, LENGTH_M, POINTS = 0.03, 0.2, 3000
PATCHED = ("initial_guesses", "SCALE_BOUNDS_REL", "fit_error", "SELECT_TOLERANCE")
ORIGINAL = tuple(getattr(fitting, name) for name in PATCHED)


def cylinder(arc_rad: float, noise_m: float, seed: int = 0) -> np.ndarray:
    """(POINTS, 3) points of a cylinder along x, over ``arc_rad`` of its section about +z."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(np.pi / 2 - arc_rad / 2, np.pi / 2 + arc_rad / 2, POINTS)
    x = rng.uniform(-LENGTH_M / 2, LENGTH_M / 2, POINTS)
    points = np.c_[x, RADIUS_M * np.cos(angle), RADIUS_M * np.sin(angle)]
    return points + rng.normal(0.0, noise_m, points.shape)


def round_starts(points: np.ndarray, kind: str) -> list:
    """The fitting's starts, and each superquadric start again with its two shorter
    half-extents set to the longer of them."""
    starts = ORIGINAL[0](points, kind)
    if kind != "superquadric":
        return starts
    return starts + [replace(start, scale=rounded_axes(start.scale[None])[0]) for start in starts]


def use(variant: tuple) -> None:
    """Set the fitting's `PATCHED` attributes to ``variant``'s values."""
    for name, value in zip(PATCHED, variant):
        setattr(fitting, name, value)


def roundness(points: np.ndarray) -> float:
    """The fitted superquadric's shortest semi-axis over its middle one."""
    scale = np.sort(fitting.fit_superquadric(points, kinds=("superquadric",), seed=0).sq.scale)
    return float(scale[0] / scale[1])


def main():
    guesses, bounds, error, tolerance = ORIGINAL
    variants = {"as is": ORIGINAL,
                "bounds x4": (guesses, (0.3, 4.0), error, tolerance),
                "round starts": (round_starts, bounds, error, tolerance),
                "round starts + seen": (round_starts, bounds, fit_error_seen, tolerance),
                "nearest": (guesses, bounds, error, NEAREST_TOLERANCE)}
    print("variant               seen  noise  roundness")
    for name, variant in variants.items():
        use(variant)
        for arc, seen in ((np.pi, "half"), (2 * np.pi, "whole")):
            for noise in (0.001, 0.002, 0.003):
                print(f"{name:20s}  {seen:5s} {noise * 1000:3.0f} mm  {roundness(cylinder(arc, noise)):.2f}")
    use(ORIGINAL)


if __name__ == "__main__":
    main()
