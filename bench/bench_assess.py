"""Time to assess each ToolArtec scan for all five tasks (goal: under 5 s on 2 cores).

Every scan the datasets stage wrote to data/raw/toolartec/ is assessed as ``ptool assess
scan.ply --task all`` meets a new tool: its points and normals (not its segmentation), its
labelled mass, the committed task models (models/) loaded for each scan. The task functions'
factors are cached after the first load (see `ptool.learning.gp`); the first, cold load is timed
separately. Writes reports/bench/assess.json with the median and maximum over all scans and the
load average beside them (the machine may be shared).
"""
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from ptool.assessment.assess import assess
from ptool.data.labels import load_labels
from ptool.io import Cloud, load_cloud
from ptool.learning.model_files import load_task_model
from ptool.tasks import TASKS

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:  # a cold cache, warm after the first load
        os.environ["PTOOL_CACHE_DIR"] = cache
        run()


def run() -> None:
    labels = load_labels(ROOT / "data" / "raw")
    artec = labels[(labels.dataset == "toolartec") & labels.has_cloud]
    masses = artec.groupby("tool").mass_kg.first()
    start = time.perf_counter()
    for task in TASKS:
        load_task_model(task, ROOT / "models")
    cold_load_s = time.perf_counter() - start
    rows = []
    for tool in sorted(masses.index):
        cloud = load_cloud(ROOT / "data" / "raw" / "toolartec" / f"{tool}.ply")
        load = os.getloadavg()[0]
        start, cpu = time.perf_counter(), time.process_time()
        result = assess(Cloud(cloud.points, cloud.normals), masses[tool], "all",
                        models=ROOT / "models")
        rows.append({"tool": tool, "points": len(cloud), "wall_s": round(time.perf_counter() - start, 2),
                     "cpu_s": round(time.process_time() - cpu, 2), "load_average_1min": load,
                     "candidates": next(iter(result.values())).candidates})
    wall = [r["wall_s"] for r in rows]
    report = {"cpus": os.cpu_count(), "scans": len(rows), "goal_s": 5.0,
              "median_wall_s_all_five_tasks": float(np.median(wall)),
              "max_wall_s_all_five_tasks": float(np.max(wall)),
              "slowest": rows[int(np.argmax(wall))]["tool"],
              "median_load_average_1min": float(np.median([r["load_average_1min"] for r in rows])),
              "cold_model_load_s": round(cold_load_s, 2), "rows": rows}
    out = ROOT / "reports" / "bench" / "assess.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: v for k, v in report.items() if k != "rows"}, indent=1))


if __name__ == "__main__":
    main()
