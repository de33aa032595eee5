"""Benchmark the task simulations: speed on 2 cores and fidelity against the authors' Gazebo runs.

Run from the repository root::

    python -m bench.bench_simulate              # 200 p-tools per task (about 10 minutes)
    python -m bench.bench_simulate --n 40       # quicker

For every task, ``n`` of the authors' ToolWeb training p-tools (seeded sample, the same p-tools
in every task; the 25-column rows reduced to the paper's 21 numbers, part kinds read from the
authors' superparaboloid flag, see ``ptool.data.authors.training_ptools``) are simulated, 3 trials each,
with ``ptool.sim.batch.simulate_many`` on a local Dask cluster of 2 single-threaded workers.
Reported per task: runs per second (wall clock, 2 workers), the projected time of the paper-scale
75 000 runs (5000 p-tools x 3 trials x 5 tasks), the peak RSS of a worker, and - where the
authors' runs exist (all but hammering) - the Spearman correlation of our value with theirs over
p-tools valid in both, and the agreement of the failure flags (a p-tool failed when all of its
runs failed; the authors' raw outputs mark a failed run with a negative number).  The machine's
load average is recorded beside the timings.  For the tasks with ToolWeb hand labels
(hammering, lifting, scooping), all 1564 training p-tools are also simulated once each and the
Spearman correlation of each labelled tool's best p-tool value with its label is reported, for
our values and for the authors' (``--no-labels`` skips this).  Writes
reports/bench/simulate.json.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from ptool.data.authors import cloud_of_rows, training_ptools, training_runs

ROOT = Path(__file__).resolve().parents[1]
TOOLWEB = Path(os.environ.get("PTOOL_DATASETS_MIRROR", ROOT.parent / "shared" / "datasets")) / "toolweb"
def label_agreement(task: str, workers: int, seed: int) -> dict | None:
    """Spearman, over ToolWeb tools with a hand label, of the label against the tool's best
    p-tool value: ours (every training p-tool, 1 trial) and the authors' (their Y)."""
    gt = TOOLWEB / f"groundtruth_{task}.csv"
    if not gt.exists():
        return None
    from ptool.sim.batch import simulate_many

    labels = pd.read_csv(gt, header=None)
    rating = dict(zip(labels[0].str.replace(".ply", "", regex=False), labels[2]))
    table = training_ptools(TOOLWEB)
    cloud = cloud_of_rows(TOOLWEB)
    with tempfile.TemporaryDirectory() as tmp:
        df = simulate_many(table, task, trials=1, out_dir=tmp, chunk_size=50, workers=workers,
                           seed=seed, on_invalid="fail")
    best = pd.Series(df["value"].to_numpy()).groupby(cloud).max()
    tools = [c for c in best.index if c in rating]
    g = np.array([rating[c] for c in tools])
    out = {"n_tools": len(tools), "n_ptools": int(len(df)), "trials": 1,
           "spearman_ours_vs_label": round(float(spearmanr(best[tools].fillna(-1), g).correlation), 3)}
    ref = training_runs(task, TOOLWEB)
    if ref is not None:
        theirs = pd.Series(ref[1]).groupby(cloud).max()
        out["spearman_authors_vs_label"] = round(float(spearmanr(theirs[tools], g).correlation), 3)
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=int(os.environ.get("PTOOL_BENCH_SIM_N", 200)))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "simulate.json"))
    ap.add_argument("--no-labels", action="store_true",
                    help="skip the agreement with ToolWeb's hand labels (all 1564 p-tools)")
    args = ap.parse_args(argv if argv is not None else [])
    from ptool.sim.batch import simulate_many
    from ptool.tasks import TASKS

    all_ptools = training_ptools(TOOLWEB)
    rng = np.random.default_rng(args.seed)
    pick = np.sort(rng.choice(len(all_ptools), size=min(args.n, len(all_ptools)), replace=False))
    table = all_ptools.iloc[pick]
    table.index.name = "ptool"
    report = {"n_ptools_per_task": int(len(pick)), "trials": 3, "workers": args.workers,
              "cpu_count": os.cpu_count(), "tasks": {}}
    total_s = 0.0
    total_cpu_s = 0.0
    for task in TASKS:
        load_before = os.getloadavg()[0]
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            df = simulate_many(table, task, trials=3, out_dir=tmp, chunk_size=10,
                               workers=args.workers, seed=args.seed, on_invalid="fail")
            wall = time.perf_counter() - t0
        runs = 3 * len(df)
        rate = runs / wall
        cpu_per_run = float(df.attrs.get("cpu_s", np.nan)) / runs
        per_task_75k = 15000 / rate
        total_s += per_task_75k
        total_cpu_s += 15000 * cpu_per_run
        reasons = pd.Series([r for t in range(3) for r in df[f"reason_{t}"]]).replace("", "ok")
        reasons = reasons.str.split(":").str[0]
        entry = {"runs": runs, "wall_s": round(wall, 2), "runs_per_s": round(rate, 2),
                 "cpu_s_per_run": round(cpu_per_run, 4),
                 "projected_15000_runs_min": round(per_task_75k / 60, 1),
                 "worker_peak_rss_mb": round(float(df.attrs.get("worker_peak_rss_mb", np.nan)), 1),
                 "load_avg_1min_before": round(load_before, 2),
                 "load_avg_1min_after": round(os.getloadavg()[0], 2),
                 "run_outcomes": {k: int(v) for k, v in reasons.value_counts().items()},
                 "ptools_failed_fraction": round(float(df["value"].isna().mean()), 3),
                 "value_quantiles_10_50_90": [round(float(q), 4) for q in
                                              df["value"].quantile([0.1, 0.5, 0.9])]}
        ref = training_runs(task, TOOLWEB)
        if ref is not None:
            _, Y, afail = ref
            ours_fail = df["value"].isna().to_numpy()
            their_fail = afail[pick]
            both = ~ours_fail & ~their_fail
            rho = spearmanr(df["value"].to_numpy()[both], Y[pick][both]).correlation if both.sum() > 2 else np.nan
            rho_med = spearmanr(df["median"].to_numpy()[both], Y[pick][both]).correlation if both.sum() > 2 else np.nan
            entry["fidelity"] = {
                "n_valid_both": int(both.sum()),
                "spearman_value_vs_authors": None if not np.isfinite(rho) else round(float(rho), 3),
                "spearman_median_vs_authors": None if not np.isfinite(rho_med) else round(float(rho_med), 3),
                "failure_flag_agreement": round(float(np.mean(ours_fail == their_fail)), 3),
                "ours_failed_fraction": round(float(ours_fail.mean()), 3),
                "authors_failed_fraction": round(float(their_fail.mean()), 3),
            }
        else:
            entry["fidelity"] = "no authors' training runs for this task in the mirror"
        if not args.no_labels:
            lab = label_agreement(task, args.workers, args.seed)
            if lab is not None:
                entry["toolweb_label_agreement"] = lab
        report["tasks"][task] = entry
        print(task, json.dumps(entry), file=sys.stderr)
    report["projected_75000_runs_min_wall"] = round(total_s / 60, 1)
    report["mean_cpu_s_per_run"] = round(total_cpu_s / 75000, 4)
    report["projected_75000_runs_min_from_cpu_on_2_free_cores"] = round(total_cpu_s / 2 / 60, 1)
    report["note"] = ("wall-clock figures depend on what else the 2 cores were running (see the "
                      "load averages); the CPU-time projection assumes 2 otherwise idle cores")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps(report, indent=1))
    return report


if __name__ == "__main__":
    main(sys.argv[1:])
