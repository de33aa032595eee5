"""Benchmark: ptool's exact GP (ptool.learning.gp.TaskFunction) against scikit-learn's GaussianProcessRegressor.

Run from the repository root::

    python -m bench.bench_gp            # full: ours n = 500..5000, sklearn n = 500..2000
    python -m bench.bench_gp --quick    # ours and sklearn at n = 500 only

Each fit runs in its own child process, which reports its wall-clock fit time, its CPU time
(user + system, all threads; less sensitive than wall time to other jobs on a shared machine,
though BLAS threads spinning while they wait count too) and its own peak
resident memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``, read at the end of the child, so
every fit is measured on its own). Both estimators get the same standardised data, the same
starting hyperparameters, the same bounds and one L-BFGS-B run (no restarts), so they solve the
same problem; the final log marginal likelihoods are reported side by side, with the test RMSE
on 1000 held-out points.

The data are a synthetic smooth function of 21 inputs (a few relevant, the rest irrelevant, on
mixed scales like a p-tool vector) with Gaussian noise, so the benchmark needs no pipeline
output. Results go to reports/bench/gp.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

N_FEATURES = 21
NOISE_STD = 0.1
ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "bench" / "gp.json"


def synthetic(n, seed=0):
    """(X, y) with X of shape (n, 21) on p-tool-like scales and y a smooth function plus noise."""
    rng = np.random.default_rng(seed)
    scales = np.array([0.05, 0.05, 0.2, 1, 1, 0, 0, 0.05, 0.05, 0.1, 1, 1, 0, 0, 0.2, 0.2, 0.2, 3, 3, 3, 1.0])
    scales = np.where(scales > 0, scales, 0.5)
    U = rng.uniform(-1.0, 1.0, size=(n, N_FEATURES))
    X = U * scales
    f = (
        np.sin(2.0 * U[:, 0]) + 0.5 * U[:, 2] ** 2 + 0.8 * U[:, 7] * U[:, 9]
        + 0.5 * np.cos(2.0 * U[:, 14]) + 0.3 * U[:, 20] + 0.2 * np.sin(3.0 * U[:, 17])
    )
    y = f + NOISE_STD * rng.standard_normal(n)
    return X, y


def _worker(which, n, seed, threads=None, warm_start=None):
    """Fit one model in this process and print a JSON line with the measurements."""
    X, y = synthetic(n + 1000, seed)
    Xtr, ytr, Xte, yte = X[:n], y[:n], X[n:], y[n:]
    import scipy.linalg  # noqa: F401  (load scipy's BLAS before limiting its threads)
    from scipy.optimize import minimize
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    from ptool.learning.gp import TaskFunction

    if threads:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=threads, user_api="blas")
    ru0 = resource.getrusage(resource.RUSAGE_SELF)
    rss_before = ru0.ru_maxrss * 1024
    d = N_FEATURES
    init = TaskFunction()
    t0 = time.perf_counter()
    if which == "ours":
        model = TaskFunction(random_state=seed, warm_start_size=warm_start).fit(Xtr, ytr)
        fit_s = time.perf_counter() - t0
        pred = model.predict(Xte)
        run = model.optimizer_runs_[0]
        warm = run.get("warm_start", {})
        out = {"n_iter": model.n_iter_, "n_fev": model.n_fev_,
               "log_marginal_likelihood": model.log_marginal_likelihood_value_,
               "message": run["message"],
               "warm_start_n": warm.get("n_samples"), "warm_start_n_fev": warm.get("n_fev")}
    else:
        bounds = init._bounds(d)
        lo, hi = np.exp(bounds[:, 0]), np.exp(bounds[:, 1])
        kernel = (
            ConstantKernel(1.0, (lo[0], hi[0]))
            * RBF(np.full(d, np.sqrt(d)), (lo[1], hi[1]))
            + WhiteKernel(0.1, (lo[-1], hi[-1]))
        )
        info = {}

        def optimizer(obj_func, initial_theta, bounds):
            res = minimize(obj_func, initial_theta, jac=True, method="L-BFGS-B", bounds=bounds,
                           options={"maxiter": init.max_iter})
            info.update(n_iter=int(res.nit), n_fev=int(res.nfev), message=str(res.message))
            return res.x, res.fun

        xm, xs = Xtr.mean(0), Xtr.std(0)
        gpr = GaussianProcessRegressor(kernel, alpha=0.0, optimizer=optimizer, normalize_y=True,
                                       n_restarts_optimizer=0, random_state=seed)
        gpr.fit((Xtr - xm) / xs, ytr)
        fit_s = time.perf_counter() - t0
        pred = gpr.predict((Xte - xm) / xs)
        out = {**info, "log_marginal_likelihood": float(gpr.log_marginal_likelihood_value_)}
    ru1 = resource.getrusage(resource.RUSAGE_SELF)
    peak = ru1.ru_maxrss * 1024
    cpu_s = (ru1.ru_utime + ru1.ru_stime) - (ru0.ru_utime + ru0.ru_stime)  # fit + test predictions
    out.update(
        impl=which, n=n, blas_threads=threads, n_features=d, fit_s=round(fit_s, 3), cpu_s=round(cpu_s, 2),
        # n_iter / n_fev count full-data steps; a warm start's subset steps are listed apart
        s_per_fev=round(fit_s / max(1, out["n_fev"] + (out.get("warm_start_n_fev") or 0)), 4),
        peak_rss_mib=round(peak / 2**20, 1), rss_before_fit_mib=round(rss_before / 2**20, 1),
        test_rmse=float(np.sqrt(np.mean((pred - yte) ** 2))), noise_std=NOISE_STD,
    )
    print(json.dumps(out))


def _run_child(which, n, seed, timeout_s, threads=None, warm_start=None):
    cmd = [sys.executable, "-m", "bench.bench_gp", "--worker", which, "--n", str(n), "--seed", str(seed)]
    if threads:
        cmd += ["--threads", str(threads)]
    if warm_start and which == "ours":
        cmd += ["--warm-start", str(warm_start)]
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {"impl": which, "n": n, "error": f"timed out after {timeout_s} s"}
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        return {"impl": which, "n": n, "error": proc.stderr.strip().splitlines()[-1:]}
    rec = json.loads(proc.stdout.strip().splitlines()[-1])
    rec.update(child_wall_s=round(wall, 2), loadavg_before=[round(v, 2) for v in load_before],
               loadavg_after=[round(v, 2) for v in os.getloadavg()])
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", choices=["ours", "sklearn"], help=argparse.SUPPRESS)
    ap.add_argument("--n", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=None, help="BLAS threads per fit (default: BLAS's own)")
    ap.add_argument("--warm-start", type=int, default=None, help="ours: TaskFunction warm_start_size")
    ap.add_argument("--quick", action="store_true", help="n = 500 only")
    ap.add_argument("--ours", type=int, nargs="*", default=None, help="sizes for ptool (default 500 1000 2000 5000)")
    ap.add_argument("--sklearn", type=int, nargs="*", default=None, help="sizes for scikit-learn (default 500 1000 2000)")
    ap.add_argument("--out", type=Path, default=OUT)
    argv = [] if argv is None else list(argv)  # called by bench/__main__.py: defaults
    args = ap.parse_args(argv)
    if args.worker:
        _worker(args.worker, args.n, args.seed, args.threads, args.warm_start)
        return 0
    ours = args.ours if args.ours is not None else ([500] if args.quick else [500, 1000, 2000, 5000])
    skl = args.sklearn if args.sklearn is not None else ([500] if args.quick else [500, 1000, 2000])
    runs = []
    for n in sorted(set(ours) | set(skl)):
        for which, sizes in (("ours", ours), ("sklearn", skl)):
            if n in sizes:
                rec = _run_child(which, n, args.seed, timeout_s=3600, threads=args.threads, warm_start=args.warm_start)
                print(json.dumps(rec), file=sys.stderr, flush=True)
                runs.append(rec)
    try:
        import threadpoolctl
        import numpy  # noqa: F401
        blas = [{k: i.get(k) for k in ("internal_api", "num_threads", "version")} for i in threadpoolctl.threadpool_info()]
    except Exception:  # pragma: no cover
        blas = []
    report = {
        "benchmark": "exact GP fit, ARD squared-exponential + noise, 21 inputs, one L-BFGS-B run",
        "command": " ".join(["python -m bench.bench_gp", *argv]),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                    "blas_default": blas},
        "memory_note": "peak_rss_mib is the child process's own peak resident set (ru_maxrss), "
                       "including the interpreter and imports (rss_before_fit_mib)",
        "runs": runs,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
