"""Assess every ToolWeb cloud as a test scan and write what the assessment chose, to compare
two versions of the code on the training data (never on a test set).

Each cloud in data/raw/toolweb/ is assessed as ``ptool assess cloud.ply --task all`` meets a new
tool: its points and normals (its given segments are ignored), its ToolWeb mass, the committed
task models. The output (Parquet) has one row per candidate p-tool: tool, candidate index, the
part kinds and fit errors, the 21 p-tool numbers, and for each task its predicted value and
whether it was chosen, with the chosen rating.

    python -m scripts.assess_toolweb OUT.parquet [--workers 2] [--fit-workers 1]
    python -m scripts.assess_toolweb --compare BEFORE.parquet AFTER.parquet
"""
import argparse
import json
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.assessment.assess import choose
from ptool.assessment.candidates import candidates
from ptool.data.labels import load_labels
from ptool.errors import PtoolError
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.io import Cloud, load_cloud
from ptool.learning.model_files import load_task_model
from ptool.tasks import TASKS

ROOT = Path(__file__).resolve().parents[1]
KEY = ["tool", "candidate"]


def _assess_one(item: tuple) -> pd.DataFrame:
    """Candidate rows of one tool, with every task's value, choice and rating."""
    tool, mass_kg, fit_workers = item
    cloud = load_cloud(ROOT / "data" / "raw" / "toolweb" / f"{tool}.ply")
    processes = {"workers": fit_workers} if fit_workers > 1 else {}  # runs on older code too
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            cands = candidates(Cloud(cloud.points, cloud.normals), mass_kg, None, 0, name=tool,
                               **processes)
        except PtoolError:
            return pd.DataFrame({"tool": [tool], "candidate": [-1]})
    table = cands.table[["grasp_kind", "action_kind", "grasp_error", "action_error",
                         "labeling", *VECTOR_NAMES]].copy()
    X = table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    for task in TASKS:
        model = load_task_model(task, ROOT / "models")
        chosen = choose(cands, model)
        table[f"{task}_value"] = model.gp.predict(X)
        table[f"{task}_chosen"] = np.arange(len(X)) == int(np.argmax(table[f"{task}_value"]))
        table[f"{task}_rating"] = chosen.rating
    return table.assign(tool=tool, candidate=np.arange(len(table)))


def write(out: Path, workers: int, fit_workers: int) -> None:
    labels = load_labels(ROOT / "data" / "raw")
    web = labels[(labels.dataset == "toolweb") & labels.has_cloud]
    items = [(t, m, fit_workers) for t, m in sorted(web.groupby("tool").mass_kg.first().items())]
    with ProcessPoolExecutor(workers) as pool:
        tables = list(pool.map(_assess_one, items))
    pd.concat(tables, ignore_index=True).to_parquet(out, index=False)
    print(f"{out}: {len(items)} tools")


def compare(before: pd.DataFrame, after: pd.DataFrame) -> dict:
    """How the candidates and the chosen ratings differ between two outputs of `write`."""
    tools = sorted(set(before.tool) & set(after.tool))
    same_count = [t for t in tools if (before.tool == t).sum() == (after.tool == t).sum()]
    b = before[before.tool.isin(same_count)].set_index(KEY).sort_index()
    a = after[after.tool.isin(same_count)].set_index(KEY).sort_index()
    diff = np.abs(b[list(VECTOR_NAMES)].to_numpy() - a[list(VECTOR_NAMES)].to_numpy())
    identical = [t for t in same_count if b.loc[t].equals(a.loc[t])]
    report = {"tools": len(tools), "same_candidate_count": len(same_count),
              "identical_tables": len(identical),
              "max_abs_vector_difference": float(diff.max()) if diff.size else 0.0}
    chosen = {}
    for task in TASKS:
        rb = before.groupby("tool")[f"{task}_rating"].first().reindex(tools)
        ra = after.groupby("tool")[f"{task}_rating"].first().reindex(tools)
        chosen[task] = {"rating_changed": int((rb != ra).sum()),
                        "mean_abs_rating_change": float(np.abs(rb - ra).mean())}
    report["ratings"] = chosen
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="?", type=Path)
    parser.add_argument("--workers", type=int, default=2, help="tools assessed at once")
    parser.add_argument("--fit-workers", type=int, default=1,
                        help="processes each assessment fits in (`candidates`' workers)")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    args = parser.parse_args()
    if args.compare:
        before, after = (pd.read_parquet(p) for p in args.compare)
        print(json.dumps(compare(before, after), indent=1))
    else:
        write(args.out, args.workers, args.fit_workers)


if __name__ == "__main__":
    main()
