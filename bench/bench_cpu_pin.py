"""Benchmark: what the CPU-kernel pin (`ptool.cpu`) costs, and which kernels change the numbers.

Run from the repository root::

    python -m bench.bench_cpu_pin            # 3 runs of each workload per kernel choice
    python -m bench.bench_cpu_pin --quick    # 1 run, smaller workloads

Each run is a child process with one kernel choice: ``pinned`` (the default: numpy and OpenBLAS
at x86-64-v3), ``numpy_own`` (``NPY_DISABLE_CPU_FEATURES`` empty: numpy's AVX-512 kernels
where the CPU has them) and, on an AVX-512 CPU, ``openblas_skylakex`` (the kernels OpenBLAS
picks on an AVX-512 Intel). Workloads: `fit_superquadric` on bench_fitting's synthetic parts,
and one exact GP fit (`TaskFunction`) on bench_gp's synthetic data, with its number of
likelihood evaluations (other numbers can change it). Each child reports the workload's CPU
seconds (user + system) and a sha256 of its results' bytes: a choice whose digest differs from
``pinned``'s computes other numbers. Results go to reports/bench/cpu_pin.json.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np

from ptool import cpu

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "bench" / "cpu_pin.json"
SIZES = {"full": {"fit": 48, "gp": 2000}, "quick": {"fit": 8, "gp": 500}}


def _choices() -> dict[str, dict[str, str]]:
    """Kernel choice -> the environment variables its child gets (beside the pin's)."""
    choices = {"pinned": {}, "numpy_own": {"NPY_DISABLE_CPU_FEATURES": ""}}
    if "avx512f" in cpu.flags():
        choices["openblas_skylakex"] = {"OPENBLAS_CORETYPE": "SkylakeX"}
    return choices


def _cpu_name() -> str:
    lines = cpu.CPUINFO.read_text().splitlines() if cpu.CPUINFO.exists() else []
    return next((line.split(":", 1)[1].strip() for line in lines
                 if line.startswith("model name")), platform.machine())


def _fit(size: int) -> tuple[bytes, dict]:
    from bench.bench_fitting import CASES, _synthetic
    from ptool.geometry.fitting import fit_superquadric

    fits = [fit_superquadric(_synthetic(case, seed)[1], seed=0).sq
            for seed in range(size // len(CASES) + 1) for case in CASES][:size]
    return b"".join(np.concatenate([sq.scale, sq.shape, sq.taper, sq.center,
                                    sq.rotation.ravel()]).tobytes() for sq in fits), {}


def _gp(size: int) -> tuple[bytes, dict]:
    from bench.bench_gp import synthetic
    from ptool.learning.gp import TaskFunction

    X, y = synthetic(size + 500, seed=0)
    model = TaskFunction(random_state=0).fit(X[:size], y[:size])
    return model.predict(X[size:]).tobytes(), {"n_fev": model.n_fev_}


def _worker(workload: str, size: int) -> None:
    """Run one workload in this process; print CPU seconds and the results' digest (JSON)."""
    def cpu_s():
        usage = resource.getrusage(resource.RUSAGE_SELF)
        return usage.ru_utime + usage.ru_stime

    start = cpu_s()
    numbers, info = {"fit": _fit, "gp": _gp}[workload](size)
    kernels = cpu.active_kernels()
    print(json.dumps({
        "cpu_s": round(cpu_s() - start, 2), "sha256": hashlib.sha256(numbers).hexdigest()[:16],
        **info, "numpy_kernels": kernels["numpy"], "openblas": kernels["openblas"]}))


def _child(workload: str, size: int, extra: dict[str, str]) -> dict:
    environ = {k: v for k, v in os.environ.items() if k not in cpu.PINNED} | extra
    proc = subprocess.run([sys.executable, "-m", "bench.bench_cpu_pin", "--worker", workload,
                           "--size", str(size)], cwd=ROOT, env=environ, capture_output=True,
                          text=True)
    if proc.returncode != 0:
        return {"error": proc.stderr.strip().splitlines()[-1:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--worker", choices=("fit", "gp"), help=argparse.SUPPRESS)
    parser.add_argument("--size", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        _worker(args.worker, args.size)
        return {}
    sizes, runs = SIZES["quick" if args.quick else "full"], 1 if args.quick else 3
    results, choices = {}, _choices()
    for workload, size in sizes.items():
        for choice, extra in choices.items():
            rows = [_child(workload, size, extra) for _ in range(runs)]
            print(f"{workload} {choice}: {rows[-1]}", file=sys.stderr)
            seconds = [r["cpu_s"] for r in rows if "cpu_s" in r]
            results.setdefault(workload, {"size": size})[choice] = {
                **rows[-1], "cpu_s": float(np.median(seconds)) if seconds else None,
                "cpu_s_runs": seconds}
        pinned = results[workload]["pinned"].get("sha256")
        for choice, row in results[workload].items():
            if choice != "size":
                row["same_numbers_as_pinned"] = pinned is not None and row.get("sha256") == pinned
    report = {"machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                          "cpu": _cpu_name(),
                          "load_average_at_start": os.getloadavg()},
              "pin": cpu.PINNED, "runs": runs, "workloads": results}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(report, indent=2) + "\n")
    return report


if __name__ == "__main__":
    main()
