"""How round the fitted bodies of round tools are, from clean clouds and from Kinect scans.

A diagnostic (ToolWeb only, never a test set) for the rolling loss from scans: for every tool
of the given categories, the candidates' longest action part (over a tool's candidates, the
part with the longest semi-axis) from its clean cloud (the candidates stage) and from its
simulated Kinect scan (the kinect_candidates stage): its longest semi-axis (m) and the ratio of
its two shorter ones (1: a round cross-section, as a rolling pin's or a bottle's is).

``--rounded-out`` also re-runs, in the rolling world, every candidate of those tools that the
validate stage checked from the Kinect scans (trial 0, `data/validation/checks/`) with its
action part's two shorter semi-axes set to the longer of them, and writes each tool's best
check as checked and rounded: whether the flat fit is what keeps the scans from rolling.

    python -m scripts.scan_cross_sections --out reports/validation/scan_cross_sections.csv \
        --rounded-out reports/validation/scan_rounded_rolling.csv
"""
import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.assessment.choice import check_many
from ptool.data.labels import category
from ptool.learning.stage import load_checks, score_range
from ptool.pipeline.params import load_params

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


def rounded_axes(axes: np.ndarray) -> np.ndarray:
    """(n, 3) semi-axes with each row's shortest set to its middle one: a round section."""
    axes = np.array(axes, dtype=np.float64)
    order, rows = np.argsort(axes, axis=1, kind="stable"), np.arange(len(axes))
    axes[rows, order[:, 0]] = axes[rows, order[:, 1]]
    return axes


def rounded(parts: pd.DataFrame) -> pd.DataFrame:
    """``parts`` (p-tools) with each action part's two shorter semi-axes set to the longer."""
    return parts.assign(**dict(zip(AXES, rounded_axes(parts[AXES].to_numpy()).T)))


def rounded_rolling(candidates: pd.DataFrame, checks_path: Path, categories: set[str],
                    seed: int, workers: int) -> pd.DataFrame:
    """Each tool of ``categories``: the best rolling check of its checked candidates as checked
    (``checked``, read from ``checks_path``) and with round action parts (``rounded``, run)."""
    checked = load_checks(checks_path, candidates, seed)
    table = candidates.loc[sorted(checked)]
    table = table[table.cloud.map(category).isin(categories)]
    floor = score_range("rolling_dough")[0]
    with ProcessPoolExecutor(workers) as pool:
        runs = check_many(rounded(table), "rolling_dough", floor, seed, pool)
    frame = pd.DataFrame({"cloud": table.cloud, "checked": [checked[r][0] for r in table.index],
                          "rounded": runs.value})
    return frame.groupby("cloud")[["checked", "rounded"]].max()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--categories", nargs="+", default=["rollingpin", "bottle"])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--rounded-out", type=Path, help="also run the rounded rolling checks")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    table = pd.concat({name: longest_parts(pd.read_parquet(ROOT / path), set(args.categories))
                       for name, path in SCANS.items()}, axis=1).round(3)
    table.to_csv(args.out)
    print(table.to_string())
    print(table.median().round(3).to_string())
    if args.rounded_out:
        p = load_params("validate", ROOT / "params.yaml")
        best = rounded_rolling(pd.read_parquet(ROOT / SCANS["kinect"]),
                               ROOT / p.checks_dir / "rolling_dough_kinect.parquet",
                               set(args.categories), p.seed, args.workers).round(3)
        best.to_csv(args.rounded_out)
        print(best.to_string())
        print(best.median().round(3).to_string())


if __name__ == "__main__":
    main()
