"""Time to assess one ToolArtec scan for all five tasks (goal: under 5 s on 2 cores).

Uses the committed task models (models/) and the scans the datasets stage wrote to
data/raw/toolartec/. Writes reports/bench/assess.json.
"""
import json
import os
import time
from pathlib import Path

import numpy as np

from ptool.assessment.assess import assess
from ptool.io import load_cloud
from ptool.data.labels import load_labels

ROOT = Path(__file__).resolve().parent.parent
SCANS = 5


def main() -> None:
    labels = load_labels(ROOT / "data" / "raw")
    artec = labels[(labels.dataset == "toolartec") & labels.has_cloud]
    masses = artec.groupby("tool").mass_kg.first()
    rows = []
    for tool in sorted(masses.index)[:SCANS]:
        cloud = load_cloud(ROOT / "data" / "raw" / "toolartec" / f"{tool}.ply")
        start, cpu = time.perf_counter(), time.process_time()
        result = assess(cloud.points, masses[tool], "all", models=ROOT / "models")
        rows.append({"tool": tool, "points": len(cloud), "wall_s": round(time.perf_counter() - start, 2),
                     "cpu_s": round(time.process_time() - cpu, 2),
                     "candidates": next(iter(result.values())).candidates})
    report = {"cpus": os.cpu_count(), "load_average": os.getloadavg(), "scans": rows,
              "median_wall_s_all_five_tasks": float(np.median([r["wall_s"] for r in rows])),
              "goal_s": 5.0}
    out = ROOT / "reports" / "bench" / "assess.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
