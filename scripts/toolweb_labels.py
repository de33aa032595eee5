"""Write data/labels/toolweb_rolling_cutting.csv: ToolWeb ratings for rolling dough and cutting
lasagne, the two tasks ToolWeb ships no labels for, from ToolWeb alone.

Each ToolWeb tool is rated as the authors' own system rates it: the best of its p-tools' values
in the authors' Gazebo training runs (``<task>_training_data_*.mat``; rows matched to clouds
through ``extracted_ptools_22-Nov-2017.mat``), turned into 1-4 by the authors' calibrated
thresholds (REFERENCE.md). No test-set label is read. Masses are the tools' masses in ToolWeb's
own label files. Tools the authors extracted no p-tool from get no rating.

    python -m scripts.toolweb_labels [TOOLWEB_DIR] [OUT]   # defaults data/raw/toolweb, the CSV
"""
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.data.authors import cloud_of_rows, training_runs
from ptool.data.labels import load_labels
from ptool.learning.calibration import ratings_from_thresholds
from ptool.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]
TASKS = ("rolling_dough", "cutting_lasagna")
OUT = ROOT / "data" / "labels" / "toolweb_rolling_cutting.csv"


def upstream_masses(toolweb: Path) -> pd.Series:
    """Mass (kg) of every ToolWeb tool in ToolWeb's own label files, by tool name."""
    labels = load_labels(toolweb.parent)
    labels = labels[(labels.dataset == "toolweb") & (labels.source == "upstream")]
    return labels.sort_values(["tool", "task"]).groupby("tool").mass_kg.first()


def derived_labels(toolweb: Path) -> pd.DataFrame:
    """Rows tool, task, rating, mass_kg, source for both tasks, sorted by tool then task."""
    cloud = cloud_of_rows(toolweb)
    masses = upstream_masses(toolweb)
    rows = []
    for task in TASKS:
        runs = training_runs(task, toolweb)
        if runs is None:
            raise SystemExit(f"{toolweb}: no {task}_training_data_*.mat")
        values = pd.Series(runs[1], index=cloud).drop("", errors="ignore")
        thresholds = np.asarray(get_task(task).authors_thresholds)
        for tool, group in values.groupby(level=0):
            best = float(group.max())
            rating = int(ratings_from_thresholds([best], thresholds)[0])
            source = (f"authors' Gazebo runs: best of {len(group)} p-tools {best:.4g}, authors' "
                      f"thresholds {' / '.join(f'{t:g}' for t in thresholds)}")
            rows.append({"tool": tool, "task": task, "rating": rating,
                         "mass_kg": masses.get(tool, np.nan), "source": source})
    table = pd.DataFrame(rows).dropna(subset=["mass_kg"])
    return table.sort_values(["tool", "task"], ascending=[True, False]).reset_index(drop=True)


def main(argv: list[str]) -> None:
    toolweb = Path(argv[0]) if argv else ROOT / "data" / "raw" / "toolweb"
    out = Path(argv[1]) if len(argv) > 1 else OUT
    table = derived_labels(toolweb)
    table.to_csv(out, index=False)
    counts = table.groupby("task").rating.value_counts().unstack(fill_value=0)
    print(f"{out}: {len(table)} rows\n{counts}")


if __name__ == "__main__":
    main(sys.argv[1:])
