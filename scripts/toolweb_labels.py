"""Write data/labels/gazebo/toolweb_rolling_cutting.csv: ToolWeb ratings for rolling dough and
cutting lasagne, the two tasks ToolWeb ships no labels for, as the authors' simulator gives
them, and print how they agree with the hand labels (data/labels/toolweb_rolling_cutting_hand.csv),
which the pipeline calibrates on. The derived ratings are kept for that comparison only.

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
from scipy.stats import spearmanr

from ptool.data.authors import cloud_of_rows, training_runs
from ptool.data.labels import load_labels, toolweb_masses
from ptool.learning.calibration import ratings_from_thresholds
from ptool.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]
TASKS = ("rolling_dough", "cutting_lasagna")
OUT = ROOT / "data" / "labels" / "gazebo" / "toolweb_rolling_cutting.csv"
HAND = ROOT / "data" / "labels" / "toolweb_rolling_cutting_hand.csv"


def derived_labels(toolweb: Path) -> pd.DataFrame:
    """Rows tool, task, rating, mass_kg, source for both tasks, sorted by tool then task."""
    cloud = cloud_of_rows(toolweb)
    masses = toolweb_masses(load_labels(toolweb.parent))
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


def agreement(derived: pd.DataFrame, hand: pd.DataFrame) -> pd.DataFrame:
    """Per task, over tools rated both ways: how many, the share rated the same, the mean
    absolute difference in rating and the Spearman correlation."""
    both = derived.merge(hand, on=["tool", "task"], suffixes=("_gazebo", "_hand"))
    rows = []
    for task, g in both.groupby("task", sort=False):
        rows.append({"task": task, "tools": len(g),
                     "same_rating": float(np.mean(g.rating_gazebo == g.rating_hand)),
                     "mean_abs_difference": float(np.mean(np.abs(g.rating_gazebo - g.rating_hand))),
                     "spearman": float(spearmanr(g.rating_gazebo, g.rating_hand).statistic)})
    return pd.DataFrame(rows).set_index("task").round(3)


def main(argv: list[str]) -> None:
    toolweb = Path(argv[0]) if argv else ROOT / "data" / "raw" / "toolweb"
    out = Path(argv[1]) if len(argv) > 1 else OUT
    table = derived_labels(toolweb)
    table.to_csv(out, index=False)
    counts = table.groupby("task").rating.value_counts().unstack(fill_value=0)
    print(f"{out}: {len(table)} rows\n{counts}")
    print(f"agreement with the hand labels ({HAND.relative_to(ROOT)}):")
    print(agreement(table, pd.read_csv(HAND)).to_string())


if __name__ == "__main__":
    main(sys.argv[1:])
