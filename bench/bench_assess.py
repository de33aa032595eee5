"""Time to assess each ToolArtec scan for all five tasks (goal: under 5 s on 2 cores).

Every scan the datasets stage wrote to data/raw/toolartec/ is assessed as ``ptool assess
scan.ply --task all`` meets a new tool: its points and normals (not its segmentation), its
labelled mass, the committed task models (models/) loaded for each scan, parts fitted in
``--workers`` processes (default 2, as the command line). The task functions' factors are
cached after the first load (see `ptool.learning.gp`); the first, cold load is timed
separately, and so is importing the modules an assessment runs (done before the timings).
Writes reports/bench/assess.json: per scan the wall and CPU seconds (this process and its
workers) and the load average when it started, and the median and maximum over all scans (the
machine may be shared: compare CPU seconds, and wall seconds at a similar load).

``--profile`` instead runs each scan in this one process and writes
reports/bench/assess_profile.json: the CPU seconds of each phase (the segmentation sweep, the
fits of the segmentations' parts, the seed cuts' fits, the GP predictions, the simulation
checks of the chosen candidates, the rest), told apart by wrapping the functions
`ptool.assessment.assess.assess` calls (a seed cut is an extraction on `SEED_POINTS` points;
every ToolArtec scan has more).

    python -m bench.bench_assess [--workers N] [--profile] [--tools NAME ...]
"""
import argparse
import json
import os
import importlib
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import ptool.assessment.assess as assess_module
import ptool.assessment.candidates as candidates_module
import ptool.assessment.choice as choice_module
from ptool.data.labels import load_labels
from ptool.io import Cloud, load_cloud
from ptool.learning.model_files import load_task_model
from ptool.tasks import TASKS

ROOT = Path(__file__).resolve().parent.parent
# Imported on first use inside an assessment; imported here so the first scan is not charged.
WARM_IMPORTS = ("ptool.assessment.assess", "sklearn.cluster")
OUT = ROOT / "reports" / "bench"
GOAL_S = 5.0


def cpu_seconds() -> float:
    """User + system CPU seconds of this process and of its children that have ended."""
    own, children = (resource.getrusage(who)
                     for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def scans(tools: list[str]) -> list[tuple[str, float]]:
    """(tool, mass kg) of every ToolArtec scan present, or of ``tools``."""
    labels = load_labels(ROOT / "data" / "raw")
    artec = labels[(labels.dataset == "toolartec") & labels.has_cloud]
    masses = artec.groupby("tool").mass_kg.first()
    return [(t, float(masses[t])) for t in (tools or sorted(masses.index))]


def timed_assessment(tool: str, mass_kg: float, models: dict, workers: int) -> dict:
    cloud = load_cloud(ROOT / "data" / "raw" / "toolartec" / f"{tool}.ply")
    load = os.getloadavg()[0]
    start, cpu = time.perf_counter(), cpu_seconds()
    result = assess_module.assess(Cloud(cloud.points, cloud.normals), mass_kg, "all",
                                  models=models, workers=workers)
    return {"tool": tool, "points": len(cloud), "wall_s": round(time.perf_counter() - start, 2),
            "cpu_s": round(cpu_seconds() - cpu, 2), "load_average_1min": round(load, 2),
            "candidates": next(iter(result.values())).candidates}


def summary(rows: list[dict]) -> dict:
    wall, cpu = ([r[k] for r in rows] for k in ("wall_s", "cpu_s"))
    loads = [r["load_average_1min"] for r in rows]
    return {"scans": len(rows), "median_wall_s_all_five_tasks": float(np.median(wall)),
            "max_wall_s_all_five_tasks": float(np.max(wall)),
            "slowest": rows[int(np.argmax(wall))]["tool"],
            "median_cpu_s": float(np.median(cpu)), "max_cpu_s": float(np.max(cpu)),
            "within_goal": int(np.sum(np.array(wall) <= GOAL_S)),
            "median_load_average_1min": float(np.median(loads)),
            "load_average_1min_range": [float(min(loads)), float(max(loads))]}


def import_seconds() -> float:
    """Wall seconds a fresh Python takes to import what an assessment runs (the command line
    pays them on every call; the timed assessments below have them done)."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import {', '.join(WARM_IMPORTS)}"], check=True)
    return round(time.perf_counter() - start, 2)


def run(workers: int, tools: list[str]) -> dict:
    start = time.perf_counter()
    models = {task: load_task_model(task, ROOT / "models") for task in TASKS}
    cold_load_s = time.perf_counter() - start
    rows = [timed_assessment(tool, mass, models, workers) for tool, mass in scans(tools)]
    return {"cpus": os.cpu_count(), "workers": workers, "goal_s": GOAL_S, **summary(rows),
            "cold_model_load_s": round(cold_load_s, 2), "import_s": import_seconds(),
            "rows": rows}


PHASES = {"segment_cloud": "segmentation_sweep", "_fits": "segmentation_fits",
          "choose": "gp_prediction", "check": "simulation_check"}
MODULES = {"segment_cloud": candidates_module, "_fits": candidates_module,
           "extract_ptools": candidates_module, "choose": assess_module, "check": choice_module}


def profiled(phases: dict):
    """Wrap the functions `candidates` and `assess` call so their CPU seconds add to ``phases``
    (``choose``'s without the simulation check it runs)."""
    def wrap(name, function):
        def timed(*args, **kwargs):
            cpu, nested = time.process_time(), phases.get("simulation_check", 0.0)
            try:
                return function(*args, **kwargs)
            finally:
                phase = PHASES.get(name)
                if name == "extract_ptools":
                    seed_cut = len(args[0]) == candidates_module.SEED_POINTS
                    phase = "seed_cut_fits" if seed_cut else "segmentation_fits"
                spent = time.process_time() - cpu
                if name == "choose":
                    spent -= phases.get("simulation_check", 0.0) - nested
                phases[phase] = phases.get(phase, 0.0) + spent
        return timed

    for name, module in MODULES.items():
        setattr(module, name, wrap(name, getattr(module, name)))


def profile(tools: list[str]) -> dict:
    models = {task: load_task_model(task, ROOT / "models") for task in TASKS}
    phases, rows = {}, []
    profiled(phases)
    for tool, mass in scans(tools):
        phases.clear()
        row = timed_assessment(tool, mass, models, 1)
        row.update({k: round(v, 2) for k, v in phases.items()})
        row["other_s"] = round(row["cpu_s"] - sum(phases.values()), 2)
        rows.append(row)
    names = sorted({k for r in rows for k in r if k not in ("tool", "points", "load_average_1min",
                                                             "candidates", "wall_s")})
    share = {k: round(float(np.sum([r.get(k, 0.0) for r in rows])) /
                      float(np.sum([r["cpu_s"] for r in rows])), 3) for k in names if k != "cpu_s"}
    return {"cpus": os.cpu_count(), "workers": 1, **summary(rows),
            "share_of_cpu": share, "rows": rows}


def main(argv: list[str] | None = None) -> dict:
    for name in WARM_IMPORTS:
        importlib.import_module(name)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--tools", nargs="+", default=[])
    args = parser.parse_args(argv or [])
    with tempfile.TemporaryDirectory() as cache:  # a cold cache, warm after the first load
        os.environ["PTOOL_CACHE_DIR"] = cache
        report = profile(args.tools) if args.profile else run(args.workers, args.tools)
    report["command"] = " ".join(["python -m bench.bench_assess", *(argv or [])])
    out = OUT / ("assess_profile.json" if args.profile else "assess.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: v for k, v in report.items() if k != "rows"}, indent=1))
    return report


if __name__ == "__main__":
    main(sys.argv[1:])
