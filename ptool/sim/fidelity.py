"""Fidelity of a task world: do its simulated values rank tools the way people rate them?

Pure functions over a table of per-p-tool values and a table of per-tool ratings (no file
reading).  A tool's value is its best p-tool's value (the paper's per-tool statistic); a failed
p-tool (NaN) counts as the score's floor, since it did not do the job.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from ptool.errors import PtoolError

# a tool is "at the ceiling" (or floor) when its best value is within this share of the score's
# range from it
EDGE_SHARE = 0.01


def best_per_tool(values, tools, floor: float) -> pd.Series:
    """Best value over each tool's p-tools.

    Parameters
    ----------
    values : (n,) float, one value per p-tool (NaN = failed run).
    tools : (n,) str, the tool each p-tool was extracted from.
    floor : the score's lowest value; failed p-tools count as it.

    Returns
    -------
    pd.Series indexed by tool, sorted by tool name.
    """
    v = np.asarray(values, float)
    t = np.asarray(tools, dtype=object)
    if v.shape != t.shape:
        raise PtoolError(f"values {v.shape} and tools {t.shape} differ in length")
    return pd.Series(np.where(np.isfinite(v), v, floor)).groupby(t).max().sort_index()


def _rho(a, b) -> float | None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 3 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return None
    return round(float(spearmanr(a, b).correlation), 3)


def fidelity(values, tools, ratings: pd.DataFrame, score_range: tuple) -> dict:
    """Agreement of a task's simulated values with people's ratings.

    Parameters
    ----------
    values : (n,) float, one simulated value per p-tool (NaN = failed).
    tools : (n,) str, the tool of each p-tool.
    ratings : DataFrame with columns ``tool``, ``rating`` (1-4) and ``category``, one row per tool.
    score_range : (floor, ceiling) of the task's score, in its units.

    Returns
    -------
    dict with ``n_tools``, ``spearman_per_tool`` (best value vs rating over rated tools),
    ``spearman_per_category`` (category means), ``at_ceiling`` / ``at_floor`` (share of rated
    tools within EDGE_SHARE of the range from either end), and ``categories``: per category the
    tool count, mean rating and mean best value, sorted by mean rating then value.
    """
    floor, ceiling = (float(x) for x in score_range)
    best = best_per_tool(values, tools, floor)
    r = ratings.drop_duplicates("tool").set_index("tool")
    common = best.index.intersection(r.index)
    if common.empty:
        raise PtoolError("no simulated tool has a rating")
    frame = pd.DataFrame({"value": best[common], "rating": r.loc[common, "rating"].astype(float),
                          "category": r.loc[common, "category"]})
    edge = EDGE_SHARE * (ceiling - floor)
    cats = frame.groupby("category").agg(n=("value", "size"), rating=("rating", "mean"),
                                         value=("value", "mean"))
    cats = cats.sort_values(["rating", "value"], ascending=False)
    return {
        "n_tools": int(len(frame)),
        "score_range": [floor, ceiling],
        "spearman_per_tool": _rho(frame.value, frame.rating),
        "spearman_per_category": _rho(cats.value, cats.rating),
        "at_ceiling": round(float(np.mean(frame.value >= ceiling - edge)), 3),
        "at_floor": round(float(np.mean(frame.value <= floor + edge)), 3),
        "categories": {k: {"n": int(row.n), "rating": round(float(row.rating), 2),
                           "value": round(float(row.value), 4)} for k, row in cats.iterrows()},
    }
