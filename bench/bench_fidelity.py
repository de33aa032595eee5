"""Fidelity benchmark: do the task worlds rank ToolWeb tools the way people rate them?

Run from the repository root::

    python -m bench.bench_fidelity                                  # all 1589 p-tools, 5 tasks
    python -m bench.bench_fidelity --tasks rolling_dough --per-tool 3 --out /tmp/f.json
    python -m bench.bench_fidelity --tasks rolling_dough --merge    # replace one task's entry
    python -m bench.bench_fidelity --trials 3 --out /tmp/f3.json     # 3 trials per p-tool
    python -m bench.bench_fidelity --from-sim data/sim --out reports/bench/fidelity_sim.json

Every ToolWeb p-tool (``data/ptools/toolweb.parquet``, the ptools stage's output) is simulated
once per task (1 trial, seed 0; ``--trials N`` for more) with ``ptool.sim.batch.simulate_many`` on
2 workers; ``--from-sim DIR`` simulates nothing and reads the simulate stage's runs of the same
p-tools (``DIR/<task>.parquet``, its trials).  Each tool's value is its best p-tool's value (the
mean of its valid trials; a failed p-tool counts as the score's floor); it is compared
with people's ratings: ToolWeb's own files for hammering, lifting and scooping
(``data/raw/toolweb/groundtruth_*.csv``) and the hand labels
``data/labels/toolweb_rolling_cutting_hand.csv`` for rolling and cutting.  Reported per task
(``ptool.sim.fidelity.fidelity``): Spearman per tool and per category, the per-category table,
the share of tools at the score's ceiling and floor, CPU seconds per run, failure reasons, and
the per-tool Spearman of each trial alone (how far one trial's figure moves).
Writes reports/bench/fidelity.json (with ``--merge``, only the tasks run are replaced in it; the
others stay, and ``earlier_runs`` names them).  ToolArtec and Kinect data are never read.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.data.labels import toolweb_ratings

ROOT = Path(__file__).resolve().parents[1]


def select(table: pd.DataFrame, per_tool: int | None, max_ptools: int | None,
           seed: int) -> pd.DataFrame:
    """A seeded subset: at most ``per_tool`` p-tools of each tool, then at most ``max_ptools``."""
    rng = np.random.default_rng(seed)
    if per_tool:
        keep = [g.index[np.sort(rng.permutation(len(g))[:per_tool])]
                for _, g in table.groupby("cloud", sort=True)]
        table = table.loc[np.sort(np.concatenate(keep))]
    if max_ptools and len(table) > max_ptools:
        table = table.iloc[np.sort(rng.choice(len(table), max_ptools, replace=False))]
    return table


def task_entry(runs: pd.DataFrame, tools, ratings, task) -> dict:
    """Fidelity of one task's runs (``value`` = mean of valid trials, ``value_<t>`` and
    ``reason_<t>`` per trial; one row per p-tool of ``tools`` (n,)), with each trial's per-tool
    Spearman and the runs' outcomes."""
    from ptool.sim.fidelity import fidelity
    from ptool.sim.run import task_module

    score_range = task_module(task).SCORE_RANGE
    rated = ratings[ratings.task == task]
    trials = sorted(int(m[1]) for c in runs.columns if (m := re.fullmatch(r"value_(\d+)", c)))
    entry = fidelity(runs["value"].to_numpy(), tools, rated, score_range)
    entry["spearman_per_tool_per_trial"] = [
        fidelity(runs[f"value_{t}"].to_numpy(), tools, rated, score_range)["spearman_per_tool"]
        for t in trials]
    reasons = pd.concat([runs[f"reason_{t}"] for t in trials]).fillna("").replace("", "ok")
    entry.update(trials=len(trials), runs=int(len(runs) * len(trials)),
                 run_outcomes={k: int(v) for k, v in
                               reasons.str.split(":").str[0].value_counts().items()})
    return entry


def run_task(table, task, ratings, workers, seed, trials=1, values_dir=None) -> dict:
    from ptool.sim.batch import simulate_many

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        df = simulate_many(table, task, trials=trials, out_dir=tmp, chunk_size=20,
                           workers=workers, seed=seed, on_invalid="fail", progress=False)
        wall = time.perf_counter() - t0
    if values_dir:
        Path(values_dir).mkdir(parents=True, exist_ok=True)
        df.assign(cloud=table["cloud"].to_numpy()).to_csv(Path(values_dir) / f"{task}.csv")
    entry = task_entry(df, table["cloud"].to_numpy(), ratings, task)
    entry.update(wall_s=round(wall, 1),
                 cpu_s_per_run=round(float(df.attrs.get("cpu_s", np.nan)) / entry["runs"], 4))
    return entry


def sim_task(table, task, ratings, sim_dir) -> dict:
    """The entry of ``task`` from the simulate stage's runs in ``sim_dir`` (no simulation)."""
    path = Path(sim_dir) / f"{task}.parquet"
    if not path.is_file():
        sys.exit(f"bench_fidelity: {path} does not exist; run `dvc repro simulate@{task}` first")
    runs = pd.read_parquet(path)
    runs = runs[runs.index.isin(table.index)]
    if runs.empty or (runs["cloud"] != table.loc[runs.index, "cloud"]).any():
        sys.exit(f"bench_fidelity: {path} does not hold runs of these p-tools")
    entry = task_entry(runs, runs["cloud"].to_numpy(), ratings, task)
    entry["source"] = str(path)
    return entry


def merged(old: dict, new: dict) -> dict:
    """``new`` with the task entries of ``old`` that it did not run, listed in ``earlier_runs``."""
    kept = {t: e for t, e in old["tasks"].items() if t not in new["tasks"]}
    return new | {"tasks": kept | new["tasks"], "earlier_runs": sorted(kept)}


def main(argv=None) -> dict:
    from ptool.tasks import TASKS

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    ap.add_argument("--per-tool", type=int, default=None, help="at most K p-tools per tool")
    ap.add_argument("--max-ptools", type=int, default=None, help="at most N p-tools in all")
    ap.add_argument("--match", default=None, help="only tools whose name matches this regex")
    ap.add_argument("--values-dir", default=None, help="also write per-p-tool values here")
    ap.add_argument("--trials", type=int, default=1, help="trials per p-tool (seeds 0..N-1)")
    ap.add_argument("--from-sim", default=None,
                    help="simulate nothing: read the simulate stage's runs in this folder")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "fidelity.json"))
    ap.add_argument("--merge", action="store_true",
                    help="keep the other tasks' entries of an existing --out file")
    args = ap.parse_args(argv if argv is not None else [])
    table = pd.read_parquet(ROOT / "data" / "ptools" / "toolweb.parquet")
    if args.match:
        table = table[table.cloud.str.contains(args.match)]
    table = select(table, args.per_tool, args.max_ptools, args.seed)
    ratings = toolweb_ratings(ROOT / "data" / "raw" / "toolweb", ROOT / "data" / "labels")
    report = {"n_ptools": int(len(table)), "n_tools": int(table.cloud.nunique()),
              "trials": None if args.from_sim else args.trials, "from_sim": args.from_sim,
              "seed": args.seed, "workers": args.workers, "cpu_count": os.cpu_count(),
              "load_avg_1min_before": round(os.getloadavg()[0], 2), "tasks": {}}
    for task in args.tasks:
        if args.from_sim:
            entry = sim_task(table, task, ratings, args.from_sim)
        else:
            entry = run_task(table, task, ratings, args.workers, args.seed, args.trials,
                             args.values_dir)
        report["tasks"][task] = entry
        print(task, {k: entry[k] for k in ("spearman_per_tool", "spearman_per_category",
                                           "at_ceiling", "at_floor",
                                           "spearman_per_tool_per_trial")},
              file=sys.stderr)
    report["load_avg_1min_after"] = round(os.getloadavg()[0], 2)
    out = Path(args.out)
    if args.merge and out.is_file():
        report = merged(json.loads(out.read_text()), report)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    return report


if __name__ == "__main__":
    main(sys.argv[1:])
