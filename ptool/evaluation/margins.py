"""How sure a cross-validated margin is: Metric 1 of ``ours`` minus a baseline's, mean over
folds as the validate stage reports it, with a bootstrap interval over categories.

The folds are grouped by category, and the tools of one category are rated alike, so a draw
resamples whole categories: in every fold, that fold's categories with replacement, each with
all its tools (the pooled figure: with all their tools in every task). Tools, not categories,
would give a narrower interval that overstates how much the folds know. A fold holds only 3 to
7 categories, and a plain bootstrap of n clusters understates their spread by sqrt((n-1)/n),
so each fold's draws are widened by sqrt(n/(n-1)) about its own margin; a fold of a single
category cannot say how much it varies, and its task's interval is NaN. The ratings are held
as the folds gave them: the interval is that of which tools are held out, not of re-training,
and an approximate one.
"""
import numpy as np
import pandas as pd

from ptool.learning.calibration import N_LEVELS


def tool_scores(pred, truth, c: int = N_LEVELS) -> np.ndarray:
    """Each tool's term of Metric 1 (`ptool.learning.calibration.metric1` is their mean) from
    ratings ``pred`` and ``truth`` (n_tools,) in 1..c: ((c-1)^2 - (pred - truth)^2) / (c-1)^2."""
    pred, truth = np.asarray(pred, float), np.asarray(truth, float)
    return ((c - 1) ** 2 - (pred - truth) ** 2) / (c - 1) ** 2


def category_draws(fold: np.ndarray, group: np.ndarray, draws: int,
                   rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """A bootstrap of each fold's categories, one ``(member, pick, size)`` per fold of ``fold``
    (n_tools,): ``member`` (n_cats, n_tools) bool, the tools of each of the fold's categories
    (``group`` (n_tools,)); ``pick`` (draws, n_cats), the categories each draw takes, with
    replacement; ``size`` (n_cats,), their tool counts."""
    out = []
    for f in np.unique(fold):
        names = np.unique(group[fold == f])
        member = (group[None, :] == names[:, None]) & (fold == f)[None, :]
        out.append((member, rng.integers(len(names), size=(draws, len(names))), member.sum(1)))
    return out


def fold_mean_draws(d: np.ndarray, folds: list) -> tuple[float, np.ndarray]:
    """The mean over folds of the tool-mean of ``d`` (n_tools,), and its (draws,) bootstrap
    under `category_draws`' ``folds``, each fold's draws widened by sqrt(n/(n-1)) about the
    fold's own mean (NaN if n = 1)."""
    margins, means = [], []
    for member, pick, size in folds:
        sums = member @ d
        margin = sums.sum() / size.sum()
        drawn = sums[pick].sum(1) / size[pick].sum(1)
        n = len(size)
        margins.append(margin)
        means.append(margin + (drawn - margin) * np.sqrt(n / (n - 1)) if n > 1
                     else np.full(len(pick), np.nan))
    return float(np.mean(margins)), np.mean(means, axis=0)


def margin_intervals(rows: pd.DataFrame, baselines=("constant", "scw"), draws: int = 10000,
                     seed: int = 0, level: float = 0.95) -> pd.DataFrame:
    """Per task and pooled, and per baseline present in ``rows``: ``margin`` (Metric 1 of
    ``ours`` minus the baseline's, mean over folds; unrated tools count as 1, as in
    `fold_metrics`), ``low`` and ``high`` (the ``level`` bootstrap interval over categories;
    every baseline of a task sees the same draws), ``below_zero`` (the share of draws at or
    below 0) and ``level``. ``rows``: the validate stage's ratings (task, fold, category, truth
    and a column per method)."""
    tail = (1 - level) / 2
    records = []
    groups = [(task, g) for task, g in rows.groupby("task", sort=False)] + [("pooled", rows)]
    for k, (task, g) in enumerate(groups):
        folds = category_draws(g["fold"].to_numpy(), g["category"].to_numpy(), draws,
                               np.random.default_rng([seed, k]))
        ours = tool_scores(g["ours"].fillna(1), g["truth"])
        for base in (b for b in baselines if b in g):
            d = ours - tool_scores(g[base].fillna(1), g["truth"])
            margin, sample = fold_mean_draws(d, folds)
            records.append({"task": task, "baseline": base, "margin": margin,
                            "low": np.quantile(sample, tail), "high": np.quantile(sample, 1 - tail),
                            "below_zero": float(np.mean(sample <= 0)) if np.isfinite(sample).all()
                            else np.nan, "level": level})
    return pd.DataFrame(records)
