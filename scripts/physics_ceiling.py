"""The physics alone on the validate stage's folds: what the worlds can give the chain.

Part (a) of the validate stage's signal budget, computed from the simulate stage's runs only
(no learning, no assessment), so it can be read as soon as a world changes: each held-out
ToolWeb tool is rated by its best simulated value over its own p-tools, through thresholds
calibrated on the training folds' tools, beside the training folds' constant rating (ToolWeb
only, never a test set). Prints Metric 1 and Spearman per task and pooled, mean over folds.

    python -m scripts.physics_ceiling
"""
from pathlib import Path

import pandas as pd

from ptool.data.labels import category, load_labels
from ptool.evaluation.validation import (best_values, fold_baselines, fold_metrics,
                                         grouped_folds, summary)
from ptool.learning.calibration import ratings_from_thresholds
from ptool.pipeline.params import load_params

ROOT = Path(__file__).resolve().parents[1]


def physics_rows(task: str, ptools: pd.DataFrame, labels: pd.DataFrame,
                 fold_of: dict[str, int], folds: int, steps: int) -> pd.DataFrame:
    """One row per held-out tool and fold: its label, the physics rating and the constant."""
    by_tool = best_values(ptools)
    rated = labels.set_index("tool")["rating"]
    rows = []
    for fold in range(folds):
        train = {t for t in rated.index if fold_of[t] != fold}
        cal, constant = fold_baselines(task, by_tool, labels, train, steps)
        for tool in sorted(t for t in rated.index if fold_of[t] == fold and t in by_tool):
            best = float(by_tool[tool].max())
            rows.append({"task": task, "fold": fold, "tool": tool, "category": category(tool),
                         "truth": int(rated[tool]), "constant": constant,
                         "physics_value": best,
                         "physics": int(ratings_from_thresholds([best], cal.thresholds)[0])})
    return pd.DataFrame(rows)


def main():
    p = load_params("validate", ROOT / "params.yaml")
    learning = load_params("learning", ROOT / "params.yaml")
    labels = load_labels(ROOT / p.raw_dir)
    labels = labels[(labels.dataset == "toolweb") & labels.has_cloud & labels.task.isin(p.tasks)]
    ptools = pd.read_parquet(ROOT / p.ptools)
    fold_of = grouped_folds(labels.tool.unique(), p.folds, p.seed)
    rows = []
    for task in p.tasks:
        sim = pd.read_parquet(ROOT / p.sim_dir / f"{task}.parquet")
        own = ptools.loc[ptools.index.intersection(sim.index)].assign(value=sim["value"])
        rows.append(physics_rows(task, own, labels[labels.task == task][["tool", "rating"]],
                                 fold_of, p.folds, learning.threshold_steps))
    table = summary(fold_metrics(pd.concat(rows, ignore_index=True), p.random_draws, p.seed))
    print(table[["physics", "constant", "random", "spearman_physics", "physics_std",
                 "constant_std"]].round(3).to_string())


if __name__ == "__main__":
    main()
