"""Trials of the rating chain on the validate stage's folds (ToolWeb only, never a test set).

The validate stage's grouped folds, thresholds and fold task functions (`ptool.evaluation.
validation`), with two kinds of variation, each reported as Metric 1 per task and pooled (the
mean over folds of each fold's pooled figure, as the stage reports it):

* the task function's length-scale floor (``--floors``, in standard deviations of each input,
  one for every task; without it, each task's committed floor, params.yaml's
  ``learning.length_scale_floor``, which was chosen from this trial);
* the value a tool gets: the highest mean minus k standard deviations over its candidates
  (``lcb<k>``), rated by the training folds' thresholds, or by thresholds calibrated on the
  chain's own output (``chain<k>``: the training tools' values so obtained against their labels;
  ``chain0 clip`` is the committed rule), or by such thresholds that give every rating to at
  least one training tool (``reach<k>``: ``calibrate_thresholds(min_per_rating=1)``);
* with ``clip`` in the variant's name, each candidate's mean clipped to the task score's
  physical range (`SCORE_RANGE` of its world) before the choice;
* with ``s<s>`` in its name (k = 0, not clipped), only the candidates inside the task
  function's support count: predictive std at most s times the prior's (signal and noise); a
  held-out tool with none is given the training folds' constant rating.

The held-out tools' candidates are the candidates stage's (``data/candidates``: every ToolWeb
cloud assessed as a test scan), so a trial costs the fold task functions' fits only.

    python -m scripts.validation_trials --floors 0.01 3 --out trials.csv
    python -m scripts.validation_trials --fold-seed 1 --out trials.csv   # another split

(``--threads 1`` when two trials share the machine's two cores.)
"""
import argparse
from itertools import product
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.evaluation.scans import load_scans
from ptool.data.labels import load_labels
from ptool.evaluation.validation import (best_values, fit_fold_gp, fold_baselines, gp_tools,
                                         grouped_folds, task_data)
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.learning.calibration import calibrate_thresholds, metric1, ratings_from_thresholds
from ptool.learning.stage import gp_settings, score_range
from ptool.pipeline.params import load_params

ROOT = Path(__file__).resolve().parents[1]
KS = (0.0, 0.5, 1.0, 2.0, 3.0, 5.0)
SUPPORTS = (0.7, 0.8, 0.9, 0.95, 0.98)


def predictions(gp, table: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std (m,) of the task function at a tool's candidates (rows of ``table``)."""
    return gp.predict(table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64), return_std=True)


def fold_ratings(task, data, fold_of, fold, cands, fit_size, seed, gp_params,
                 steps) -> pd.DataFrame:
    """Every variant's rating of the held-out tools of one fold (one row per tool)."""
    labels = data.labels.set_index("tool")["rating"]
    train = {t for t in labels.index if fold_of.get(t, -1) != fold}
    cal, constant = fold_baselines(task, best_values(data.ptools), data.labels, train, steps)
    test = [t for t in labels.index if fold_of.get(t) == fold]
    gp, _ = fit_fold_gp(data, gp_tools(data, test), fit_size, seed, gp_params)
    pred = {t: predictions(gp, table) for t, table in cands.groupby("cloud") if t in labels.index}
    low, high = score_range(task)
    means = {False: {t: m for t, (m, _) in pred.items()},
             True: {t: np.clip(m, low, high) for t, (m, _) in pred.items()}}
    prior = np.sqrt(gp.signal_variance_ + gp.noise_variance_)
    rows = []
    variants = [(clip, k, np.inf) for clip, k in product((False, True), KS)]
    variants += [(False, 0.0, s) for s in SUPPORTS]
    for clip, k, support in variants:
        inside = {t: s <= support * prior for t, (_, s) in pred.items()}
        chosen = {t: float((means[clip][t] - k * s)[inside[t]].max())
                  for t, (_, s) in pred.items() if inside[t].any()}
        train_values = {t: np.array([v]) for t, v in chosen.items() if t in train}
        train_labels = {t: int(labels[t]) for t in train_values}
        chain, reach = (calibrate_thresholds(train_values, train_labels, steps=steps,
                                             min_per_rating=m).thresholds for m in (0, 1))
        for tool in sorted(set(labels.index) - train):
            row = {"task": task, "fold": fold, "tool": tool, "k": k, "clip": clip,
                   "support": support, "truth": int(labels[tool]), "constant": constant,
                   "lcb": 1, "chain": 1, "reach": 1}
            if tool in pred and tool not in chosen:  # no candidate in the task function's support
                row |= {"lcb": constant, "chain": constant, "reach": constant}
            if tool in chosen:
                v = [chosen[tool]]
                row |= {"lcb": int(ratings_from_thresholds(v, cal.thresholds)[0]),
                        "chain": int(ratings_from_thresholds(v, chain)[0]),
                        "reach": int(ratings_from_thresholds(v, reach)[0])}
            rows.append(row)
    return pd.DataFrame(rows)


def summary(rows: pd.DataFrame) -> pd.DataFrame:
    """Metric 1 per (floor, rule) and task, and pooled (mean over folds)."""
    long = rows.melt(id_vars=["floor", "task", "fold", "tool", "k", "clip", "support", "truth"],
                     value_vars=["lcb", "chain", "reach", "constant"], var_name="rule", value_name="rating")
    long["variant"] = np.where(long.rule == "constant", "constant",
                               long.rule + long.k.map("{:g}".format)
                               + np.where(long["clip"], " clip", "")
                               + long.support.map(lambda s: "" if np.isinf(s) else f" s{s:g}"))
    long = long[(long.rule != "constant") | ((long.k == 0) & ~long["clip"]
                                             & np.isinf(long.support))]
    score = lambda g: metric1(g.rating, g.truth)                       # noqa: E731
    keys = ["floor", "variant"]
    per_task = long.groupby(keys + ["task"]).apply(score).unstack("task")
    per_task["pooled"] = long.groupby(keys + ["fold"]).apply(score).groupby(keys).mean()
    return per_task.round(3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--floors", type=float, nargs="+",
                        help="length-scale floors to try (default: each task's committed one)")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--threads", type=int, help="BLAS threads per fit (default: params.yaml's)")
    parser.add_argument("--fold-seed", type=int,
                        help="seed of the grouped folds (default: params.yaml's validate.seed)")
    args = parser.parse_args()
    p = load_params("validate", ROOT / "params.yaml")
    learning = load_params("learning", ROOT / "params.yaml")
    labels = load_labels(ROOT / p.raw_dir)
    labels = labels[(labels.dataset == "toolweb") & labels.has_cloud & labels.task.isin(p.tasks)]
    cands, _ = load_scans(ROOT / p.candidates_dir)
    ptools = pd.read_parquet(ROOT / p.ptools)
    augmented = pd.read_parquet(ROOT / p.augmented)
    fold_seed = p.seed if args.fold_seed is None else args.fold_seed
    fold_of = grouped_folds(labels.tool.unique(), p.folds, fold_seed)
    rows = []
    for task in p.tasks:
        data = task_data(task, ptools, augmented, labels, ROOT / p.sim_dir, ROOT / p.learning_dir)
        for floor in args.floors or ["committed"]:
            floors = learning.length_scale_floor if floor == "committed" else {task: floor}
            gp_params = gp_settings(learning.gp, floors, task)
            if args.threads:
                gp_params["n_threads"] = args.threads
            for fold in range(p.folds):
                ratings = fold_ratings(task, data, fold_of, fold, cands, learning.fit_size,
                                       p.seed, gp_params, learning.threshold_steps)
                rows.append(ratings.assign(floor=floor))
                print(task, floor, fold, flush=True)
    table = summary(pd.concat(rows, ignore_index=True))
    table.to_csv(args.out)
    print(table.to_string())


if __name__ == "__main__":
    main()
