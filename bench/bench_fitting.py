"""Benchmark: superquadric fitting accuracy and speed, and p-tool extraction on ToolWeb.

Run from the repository root::

    python -m bench.bench_fitting            # everything (about 2-3 minutes on 2 cores)
    python -m bench.bench_fitting --quick    # synthetic recovery and timings only

Measured:

- recovery on synthetic parts (plain, boxy, tapered superquadrics and superparaboloids) under
  random rigid placements with Gaussian noise of 1 % of the largest half-extent, 1000 points:
  relative scale error, absolute shape and taper errors, whether the kind and axis were found;
- milliseconds per single-model fit (one `fit_model` least-squares run on 1000 points) and per
  whole `fit_superquadric` call (both kinds, all starts), median over many segments; wall time
  and this process's CPU time (less sensitive to other jobs on a shared machine);
- wall time to extract the p-tools of all 116 ToolWeb clouds in 2 processes, and the number of
  p-tools beside the authors' 1564 (``extracted_ptools_22-Nov-2017.mat``).

The load average is recorded beside the timings: on a shared machine wall times grow with it.
Results go to reports/bench/fitting.json.
"""
from __future__ import annotations

import argparse
import gzip
import io
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "bench" / "fitting.json"
MIRROR = Path("/work/shared/datasets/toolweb")
AUTHORS_MAT = "extracted_ptools_22-Nov-2017.mat"
AUTHORS_COUNT = 1564
NOISE = 0.01
CASES = {
    "plain": ("superquadric", [0.02, 0.03, 0.08], [0.5, 1.0], [0.0, 0.0]),
    "boxy": ("superquadric", [0.02, 0.025, 0.06], [0.2, 0.5], [0.0, 0.0]),
    "pinched": ("superquadric", [0.015, 0.02, 0.05], [1.2, 0.7], [0.0, 0.0]),
    "tapered": ("superquadric", [0.02, 0.03, 0.08], [1.0, 1.0], [0.4, -0.3]),
    "tapered_cylinder": ("superquadric", [0.015, 0.02, 0.07], [0.3, 1.0], [0.5, 0.5]),
    "paraboloid": ("superparaboloid", [0.04, 0.05, 0.03], [0.5, 1.0], [0.0, 0.0]),
    "flat_bowl": ("superparaboloid", [0.04, 0.04, 0.02], [0.3, 1.0], [0.0, 0.0]),
    "cone": ("superparaboloid", [0.03, 0.035, 0.05], [1.0, 1.0], [0.0, 0.0]),
}


def _synthetic(case: str, seed: int):
    from ptool.geometry.superquadric import Superquadric, sample_superquadric

    kind, scale, shape, taper = CASES[case]
    truth = Superquadric(kind, scale, shape, taper, Rotation.random(random_state=seed).as_matrix(),
                         np.random.default_rng(seed).uniform(-1, 1, 3))
    points = sample_superquadric(truth, 1000, seed)
    noise = np.random.default_rng(seed + 1000).normal(size=points.shape) * NOISE * max(scale)
    return truth, points + noise


def recovery(seeds: int) -> dict:
    """Per case: median and max of the errors over ``seeds`` random placements."""
    from ptool.geometry.fitting import fit_superquadric

    out = {}
    for case in CASES:
        rows = []
        for seed in range(seeds):
            truth, points = _synthetic(case, seed)
            fit = fit_superquadric(points, seed=0).sq
            flip = np.sign(fit.rotation[:, 2] @ truth.rotation[:, 2])
            rows.append([np.max(np.abs(fit.scale / truth.scale - 1)),
                         np.max(np.abs(fit.shape - truth.shape)),
                         np.max(np.abs(fit.taper * flip - truth.taper)),
                         fit.kind == truth.kind,
                         abs(fit.rotation[:, 2] @ truth.rotation[:, 2]) > 0.99])
        rows = np.array(rows, dtype=float)
        out[case] = {"scale_rel_error_median": float(np.median(rows[:, 0])),
                     "scale_rel_error_max": float(rows[:, 0].max()),
                     "shape_abs_error_median": float(np.median(rows[:, 1])),
                     "shape_abs_error_max": float(rows[:, 1].max()),
                     "taper_abs_error_median": float(np.median(rows[:, 2])),
                     "taper_abs_error_max": float(rows[:, 2].max()),
                     "kind_correct_fraction": float(rows[:, 3].mean()),
                     "axis_correct_fraction": float(rows[:, 4].mean()),
                     "placements": seeds}
    return out


def _timed(function, repeats: int) -> tuple[float, float]:
    wall, cpu = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        function()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return 1e3 * float(np.median(wall)), 1e3 * float(np.median(cpu))


def timings(segments: int) -> dict:
    from threadpoolctl import threadpool_limits

    from ptool.geometry.fitting import fit_model, fit_superquadric, initial_guesses

    clouds = [_synthetic(case, seed)[1] for seed in range(segments // len(CASES) + 1)
              for case in CASES][:segments]
    fit_superquadric(clouds[0])  # warm up imports and caches
    single_wall, single_cpu, full_wall, full_cpu = [], [], [], []
    for points in clouds:
        with threadpool_limits(1, user_api="blas"):  # as fit_superquadric runs it
            start = initial_guesses(points, "superquadric")[0]
            w, c = _timed(lambda: fit_model(points, start), 3)
        single_wall.append(w)
        single_cpu.append(c)
        w, c = _timed(lambda: fit_superquadric(points), 1)
        full_wall.append(w)
        full_cpu.append(c)
    return {"segments": segments, "points_per_segment": 1000,
            "single_model_fit_ms_wall_median": float(np.median(single_wall)),
            "single_model_fit_ms_cpu_median": float(np.median(single_cpu)),
            "full_fit_superquadric_ms_wall_median": float(np.median(full_wall)),
            "full_fit_superquadric_ms_cpu_median": float(np.median(full_cpu)),
            "goal_single_ms": 30, "goal_full_ms": 100}


def _toolweb_clouds() -> list[tuple]:
    """(name, points, segments, mass_kg) of every ToolWeb cloud in the mirror."""
    import scipy.io as sio
    from plyfile import PlyData

    from ptool.geometry.ptool import MASS_BOUNDS_KG

    mat = sio.loadmat(MIRROR / AUTHORS_MAT)
    masses = {str(n[0]).removesuffix(".ply"): float(m)
              for n, m in zip(mat["tool_names"][0], mat["tool_masses"].ravel())}
    default = float(np.median(list(masses.values())))
    clouds = []
    for path in sorted(MIRROR.glob("*.ply.gz")):
        name = path.name.removesuffix(".ply.gz")
        vertex = PlyData.read(io.BytesIO(gzip.decompress(path.read_bytes())))["vertex"]
        points = np.column_stack([vertex[c] for c in "xyz"]).astype(np.float64)
        segments = (np.asarray(vertex["segm"], np.int64)
                    if "segm" in vertex.data.dtype.names else None)
        mass = float(np.clip(masses.get(name, default), *MASS_BOUNDS_KG))
        clouds.append((name, points, segments, mass))
    return clouds


def toolweb() -> dict:
    import scipy.io as sio

    from ptool.geometry.extraction import extract_all

    clouds = _toolweb_clouds()
    load_before = os.getloadavg()
    start = time.perf_counter()
    table, failures = extract_all(clouds, seed=0, max_workers=2)
    wall = time.perf_counter() - start
    authors = sio.loadmat(MIRROR / AUTHORS_MAT)
    authors_per_cloud = [len(p) for p in authors["ptools"][0]]
    per_cloud = table.groupby("cloud").size().reindex([c[0] for c in clouds], fill_value=0)
    return {"clouds": len(clouds), "workers": 2, "wall_s": wall, "goal_wall_s": 120,
            "load_average_before": list(load_before), "load_average_after": list(os.getloadavg()),
            "ptools": int(len(table)), "authors_ptools": AUTHORS_COUNT,
            "authors_ptools_in_mat": int(authors["all_ptools"].shape[0]),
            "ptools_per_cloud_median": float(per_cloud.median()),
            "authors_ptools_per_cloud_median": float(np.median(authors_per_cloud)),
            "clipped_ptools": int(table.clipped.sum()),
            "failed_segments": int(len(failures)),
            "failure_reasons": failures.reason.value_counts().to_dict(),
            "segment_fit_error_median": float(
                table.drop_duplicates("cloud grasp_segment".split()).grasp_error.median())}


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the ToolWeb extraction")
    args = parser.parse_args(argv or [])
    report = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                          "load_average_at_start": list(os.getloadavg())},
              "recovery_1pct_noise": recovery(3 if args.quick else 10),
              "timing": timings(16 if args.quick else 40)}
    if not args.quick:
        report["toolweb_extraction"] = toolweb()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    return report


if __name__ == "__main__":
    main(sys.argv[1:])
