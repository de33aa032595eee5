"""How round the fitted bodies of round tools are, from clean clouds and from Kinect scans.

A diagnostic (ToolWeb only, never a test set) for the rolling loss from scans: for every tool
of the given categories, the candidates' longest action part (over a tool's candidates, the
part with the longest semi-axis) from its clean cloud (the candidates stage) and from its
simulated Kinect scan (the kinect_candidates stage): its longest semi-axis (m) and the ratio of
its two shorter ones (1: a round cross-section, as a rolling pin's or a bottle's is).

    python -m scripts.scan_cross_sections --out reports/validation/scan_cross_sections.csv
"""
import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.data.labels import category

ROOT = Path(__file__).resolve().parents[1]
AXES = ["action_a1_m", "action_a2_m", "action_a3_m"]
SCANS = {"clean": "data/candidates/toolweb.parquet",
         "kinect": "data/kinect_candidates/toolweb.parquet"}


def longest_parts(candidates: pd.DataFrame, categories: set[str]) -> pd.DataFrame:
    """One row per tool of ``categories`` (index: tool): ``length_m``, the longest action-part
    semi-axis over its ``candidates``, and ``roundness``, that part's shortest semi-axis over
    its middle one."""
    rows = {}
    for tool, group in candidates[candidates.cloud.map(category).isin(categories)].groupby("cloud"):
        axes = np.sort(group[AXES].to_numpy(dtype=np.float64), axis=1)
        part = axes[np.argmax(axes[:, 2])]
        rows[tool] = {"length_m": part[2], "roundness": part[0] / part[1]}
    return pd.DataFrame.from_dict(rows, orient="index")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--categories", nargs="+", default=["rollingpin", "bottle"])
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    table = pd.concat({name: longest_parts(pd.read_parquet(ROOT / path), set(args.categories))
                       for name, path in SCANS.items()}, axis=1).round(3)
    table.to_csv(args.out)
    print(table.to_string())
    print(table.median().round(3).to_string())


if __name__ == "__main__":
    main()
