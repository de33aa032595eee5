"""Ratings from task scores: Metric 1, thresholds, their calibration, and the chance baselines.

A task score (a simulation value, or a task function's prediction) becomes a rating 1-4 by three
ordered thresholds a <= b <= c: below a gives 1, below b gives 2, below c gives 3, else 4.
Metric 1 (REFERENCE.md) compares ratings s with ground-truth labels g on a scale of c levels:

    Metric 1 = mean over tools of ((c - 1)^2 - (s - g)^2) / (c - 1)^2.

The authors calibrated the thresholds per task by brute force: 100 candidate values per threshold
spread over the observed range of each training tool's best p-tool value, keeping the triple that
maximises Metric 1 against the tools' labels, ties broken by the lowest entropy of the rating
histogram. :func:`calibrate_thresholds` departs from that grid (issue 14): its candidates are the
midpoints between consecutive distinct best values, plus one value below all of them and one
above, and thresholds may be equal (a rating band may be empty). So every rating stays reachable
(the first threshold is no longer the lowest value, the last may lie above the highest), every
constant rating can be expressed, and the optimum is never worse than the best constant. Ties go
to the HIGHEST entropy (the most even use of the four ratings), not toward empty classes. The
squared error of a triple is a sum of one term per threshold, so the whole search is one
broadcast sum (milliseconds).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ptool.errors import PtoolError

__all__ = [
    "metric1",
    "ratings_from_thresholds",
    "calibrate_thresholds",
    "threshold_candidates",
    "Calibration",
    "random_baseline",
    "RandomBaseline",
    "constant_baseline",
]

N_LEVELS = 4


def _ratings(values, name, c=N_LEVELS):
    try:
        r = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise PtoolError(f"{name} must be integer ratings 1..{c}") from None
    if r.ndim != 1:
        r = r.reshape(-1)
    if r.size == 0:
        raise PtoolError(f"{name} is empty; give at least one rating")
    if not np.all(np.isfinite(r)) or np.any(r != np.round(r)) or r.min() < 1 or r.max() > c:
        raise PtoolError(f"{name} must hold integer ratings in 1..{c}; got values {np.unique(r)[:10].tolist()}")
    return r.astype(np.int64)


def metric1(pred, truth, c=N_LEVELS):
    """Metric 1 of predicted ratings against ground-truth labels.

    Parameters
    ----------
    pred, truth : array-like of int, shape (n_tools,)
        Ratings in 1..c.
    c : int
        Number of rating levels (4 in the paper).

    Returns
    -------
    float
        mean(((c-1)^2 - (pred - truth)^2) / (c-1)^2), 1 for a perfect rating, 0 when every
        rating is as far off as possible.
    """
    if int(c) != c or c < 2:
        raise PtoolError(f"c must be an integer >= 2 (number of rating levels); got {c!r}")
    c = int(c)
    s = _ratings(pred, "pred", c)
    g = _ratings(truth, "truth", c)
    if s.shape != g.shape:
        raise PtoolError(f"pred has {s.size} ratings but truth has {g.size}; they must match")
    m = (c - 1) ** 2
    return float(np.mean((m - (s - g) ** 2) / m))


def _thresholds(thresholds):
    t = np.asarray(thresholds, dtype=np.float64)
    if t.shape != (3,) or not np.all(np.isfinite(t)) or not (t[0] <= t[1] <= t[2]):
        raise PtoolError(f"thresholds must be three finite, non-decreasing numbers (a, b, c); got {thresholds!r}")
    return t


def ratings_from_thresholds(values, thresholds):
    """Ratings 1-4 from scores: below a -> 1, below b -> 2, below c -> 3, else 4.

    Parameters
    ----------
    values : array-like of float
        Task scores (any shape).
    thresholds : (a, b, c)
        Non-decreasing thresholds.

    Returns
    -------
    ndarray of int64, same shape as values
    """
    t = _thresholds(thresholds)
    v = np.asarray(values, dtype=np.float64)
    if np.any(np.isnan(v)):
        raise PtoolError("values contain NaN; a score is needed for every p-tool to rate it")
    return (1 + np.searchsorted(t, v, side="right")).astype(np.int64)


@dataclass(frozen=True)
class Calibration:
    """Result of :func:`calibrate_thresholds`.

    Attributes
    ----------
    thresholds : (float, float, float)
        a <= b <= c, from the candidates (equal thresholds: an empty rating band).
    metric1 : float
        Metric 1 of the calibrated ratings against the labels.
    entropy : float
        Shannon entropy (nats) of the rating histogram (the tie-breaker).
    rating_counts : (int, int, int, int)
        Number of tools rated 1, 2, 3, 4.
    n_ties : int
        Number of candidate triples with the same best Metric 1.
    best_values : ndarray of shape (n_tools,)
        Each tool's best (highest) value, in the order of the labels.
    """

    thresholds: tuple
    metric1: float
    entropy: float
    rating_counts: tuple
    n_ties: int
    best_values: np.ndarray


def _best_values(values_by_tool, labels):
    if isinstance(values_by_tool, Mapping):
        if not isinstance(labels, Mapping):
            raise PtoolError("values_by_tool is a mapping tool -> values, so labels must be a mapping tool -> rating")
        missing = sorted(set(values_by_tool) - set(labels), key=str)
        if missing:
            raise PtoolError(f"no label for tools {missing[:10]}; every tool needs a rating")
        tools = list(values_by_tool)
        groups = [values_by_tool[t] for t in tools]
        lab = [labels[t] for t in tools]
    else:
        groups = list(values_by_tool)
        lab = list(labels.values()) if isinstance(labels, Mapping) else list(np.asarray(labels).reshape(-1))
        tools = list(range(len(groups)))
        if len(lab) != len(groups):
            raise PtoolError(f"{len(groups)} tools of values but {len(lab)} labels; they must match")
    if not groups:
        raise PtoolError("values_by_tool is empty; give each training tool's p-tool values")
    best = np.empty(len(groups))
    for i, (t, g) in enumerate(zip(tools, groups)):
        v = np.asarray(g, dtype=np.float64).reshape(-1)
        v = v[np.isfinite(v)]
        if v.size == 0:
            raise PtoolError(f"tool {t!r} has no finite value (all simulations failed?); drop it or re-simulate")
        best[i] = v.max()
    return best, _ratings(lab, "labels")


def threshold_candidates(best: np.ndarray, steps: int) -> np.ndarray:
    """Candidate thresholds (sorted): midpoints between consecutive distinct values of ``best``
    (at most ``steps - 2`` of them, evenly spaced in rank when there are more), one value below
    every best value and one above (each a span away, so a band may hold no training tool)."""
    u = np.unique(best)
    mids = 0.5 * (u[:-1] + u[1:])
    if len(mids) > steps - 2:
        mids = mids[np.unique(np.round(np.linspace(0, len(mids) - 1, steps - 2)).astype(int))]
    pad = max(float(u[-1] - u[0]), 1e-9)
    return np.r_[u[0] - pad, mids, u[-1] + pad]


def calibrate_thresholds(values_by_tool, labels, steps=100, min_per_rating=0, min_recall=0.0):
    """Exact search of thresholds a <= b <= c maximising Metric 1 of each tool's best value vs
    its label.

    Parameters
    ----------
    values_by_tool : mapping tool -> array-like, or sequence of array-likes
        Each training tool's p-tool values (NaN / inf entries, e.g. failed runs, are ignored).
    labels : mapping tool -> rating, or sequence of ratings in the same order
        Ground-truth ratings 1..4.
    steps : int
        At most this many candidate values per threshold (:func:`threshold_candidates`).
    min_per_rating : int
        Only triples that give every rating to at least this many tools (so that every rating
        is reachable by values like the training tools'); when no triple does, none is required.
    min_recall : float
        0-1: only triples that rate at least this share of the tools of each label present
        with that label (their in-sample recall); when no triple does, none is required.

    Returns
    -------
    Calibration
        Best thresholds; among triples with equal Metric 1 the one whose rating histogram has the
        highest entropy, then the lexicographically smallest (a, b, c).

    Notes
    -----
    With ``N[i, l]`` the number of tools of label l whose best value is below candidate i, a
    triple (i, j, k) rates ``N[i]`` tools 1, ``N[j] - N[i]`` tools 2, ``N[k] - N[j]`` tools 3 and
    the rest 4, so its total squared error is ``f1[i] + f2[j] + f3[k] + const`` (one term per
    threshold). All triples are scored at once by broadcasting; the search is exact.
    """
    steps = int(steps)
    if not 0 <= min_recall <= 1:
        raise PtoolError(f"min_recall is a share of each label's tools, 0-1; got {min_recall}")
    if steps < 3:
        raise PtoolError(f"steps must be at least 3 (three thresholds); got {steps}")
    best, lab = _best_values(values_by_tool, labels)
    grid = threshold_candidates(best, steps)
    n_grid = len(grid)
    # below[i, l]: tools of label l+1 with best value < grid[i]
    below = np.zeros((n_grid, N_LEVELS), dtype=np.int64)
    for l in range(N_LEVELS):
        below[:, l] = np.searchsorted(np.sort(best[lab == l + 1]), grid, side="left")
    total = np.bincount(lab - 1, minlength=N_LEVELS)
    r = np.arange(1, N_LEVELS + 1)
    cost = (r[:, None] - r[None, :]) ** 2  # cost[rating-1, label-1]
    f1 = below @ (cost[0] - cost[1])
    f2 = below @ (cost[1] - cost[2])
    f3 = below @ (cost[2] - cost[3])
    const = int(total @ cost[3])
    sse = f1[:, None, None] + f2[None, :, None] + f3[None, None, :] + const
    i, j, k = np.ogrid[:n_grid, :n_grid, :n_grid]
    nb = below.sum(axis=1)
    n = len(lab)
    allowed = (i <= j) & (j <= k)
    if min_per_rating > 0:
        reach = allowed & (np.minimum(np.minimum(nb[i], nb[j] - nb[i]),
                                      np.minimum(nb[k] - nb[j], n - nb[k])) >= min_per_rating)
        allowed = reach if reach.any() else allowed
    if min_recall > 0:
        recalled = _recall_mask(below, total, (i, j, k), min_recall) & allowed
        allowed = recalled if recalled.any() else allowed
    sse = np.where(allowed, sse, np.iinfo(np.int64).max)
    best_sse = sse.min()
    ties = np.argwhere(sse == best_sse)  # lexicographic order
    counts = np.stack(
        [nb[ties[:, 0]], nb[ties[:, 1]] - nb[ties[:, 0]], nb[ties[:, 2]] - nb[ties[:, 1]], n - nb[ties[:, 2]]],
        axis=1,
    )
    p = counts / n
    with np.errstate(divide="ignore", invalid="ignore"):
        ent = -np.sum(np.where(p > 0, p * np.log(p), 0.0), axis=1)
    # highest entropy; equal entropies (up to rounding) resolved by the first triple in order
    pick = int(np.flatnonzero(ent >= ent.max() - 1e-12)[0])
    a, b, c = (float(grid[t]) for t in ties[pick])
    m = (N_LEVELS - 1) ** 2
    return Calibration(
        thresholds=(a, b, c),
        metric1=float((n * m - best_sse) / (n * m)),
        entropy=float(ent[pick]),
        rating_counts=tuple(int(x) for x in counts[pick]),
        n_ties=int(len(ties)),
        best_values=best,
    )


def _recall_mask(below: np.ndarray, total: np.ndarray, ijk, min_recall: float) -> np.ndarray:
    """Whether each triple of grid indices ``ijk`` (three broadcastable index arrays) rates at
    least ``min_recall`` of every present label's tools with their label; ``below`` (n_grid, 4)
    and ``total`` (4,) as in `calibrate_thresholds`."""
    i, j, k = ijk
    hits = (below[i, 0], below[j, 1] - below[i, 1], below[k, 2] - below[j, 2],
            total[3] - below[k, 3])
    mask = np.ones(np.broadcast_shapes(i.shape, j.shape, k.shape), dtype=bool)
    for label, hit in enumerate(hits):
        if total[label] > 0:          # an absent label has no recall to require
            mask &= hit / total[label] >= min_recall
    return mask


class RandomBaseline(NamedTuple):
    """Metric 1 of uniformly random ratings: mean, std and the one-sided p < 0.05 value."""

    mean: float
    std: float
    p05: float


def random_baseline(truth, draws=100_000, seed=0, c=N_LEVELS):
    """Metric 1 of ratings drawn uniformly from 1..c, ``draws`` times.

    Parameters
    ----------
    truth : array-like of int, shape (n_tools,)
    draws : int
    seed : int

    Returns
    -------
    RandomBaseline
        ``(mean, std, p05)`` with ``p05 = mean + 1.645 std`` (normal approximation): a score above
        it is better than chance at the 5 % level.
    """
    g = _ratings(truth, "truth", c)
    draws = int(draws)
    if draws < 2:
        raise PtoolError(f"draws must be at least 2; got {draws}")
    rng = np.random.default_rng(seed)
    m = (c - 1) ** 2
    scores = np.empty(draws)
    chunk = max(1, 4_000_000 // g.size)
    for d0 in range(0, draws, chunk):
        d1 = min(draws, d0 + chunk)
        s = rng.integers(1, c + 1, size=(d1 - d0, g.size))
        scores[d0:d1] = np.mean((m - (s - g) ** 2) / m, axis=1)
    mean, std = float(scores.mean()), float(scores.std())
    return RandomBaseline(mean, std, mean + 1.645 * std)


def constant_baseline(truth, rating=2, c=N_LEVELS):
    """Metric 1 of answering the same rating (2 by default, as in REFERENCE.md) for every tool."""
    g = _ratings(truth, "truth", c)
    return metric1(np.full(g.shape, rating), g, c)
