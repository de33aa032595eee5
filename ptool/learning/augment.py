"""Augment p-tools by interpolating between close neighbours (paper, Section IV).

Each p-tool is paired with its nearest neighbours among p-tools of the same part kinds
(distances in per-column standardised units); a pair closer than ``close_factor`` times the
mean nearest-neighbour distance yields ``samples_per_pair`` points on the segment between
them, at seeded random positions. Samples outside the valid ranges are dropped.
"""
import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ptool.errors import PtoolError


def close_pairs(X: np.ndarray, neighbours: int = 1, close_factor: float = 1.0) -> np.ndarray:
    """Unordered index pairs (m, 2) of rows of ``X`` (n, d) that are close neighbours."""
    if len(X) < 2:
        return np.empty((0, 2), dtype=np.int64)
    scale = X.std(axis=0)
    Z = X / np.where(scale > 0, scale, 1.0)
    k = min(neighbours, len(X) - 1)
    dist, idx = cKDTree(Z).query(Z, k=k + 1)
    dist, idx = dist[:, 1:], idx[:, 1:]
    limit = close_factor * dist[:, 0].mean()
    rows = np.repeat(np.arange(len(X)), k)
    keep = (dist.ravel() <= limit) & (rows != idx.ravel())  # duplicates may list themselves
    pairs = np.sort(np.column_stack([rows[keep], idx.ravel()[keep]]), axis=1)
    return np.unique(pairs, axis=0)


def interpolate(X: np.ndarray, pairs: np.ndarray, samples_per_pair: int,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Points between each pair: (m * samples_per_pair, d) and their (pair index, t)."""
    t = rng.random((len(pairs), samples_per_pair))
    a, b = X[pairs[:, 0]], X[pairs[:, 1]]
    samples = a[:, None, :] + t[..., None] * (b - a)[:, None, :]
    origin = np.column_stack([np.repeat(np.arange(len(pairs)), samples_per_pair), t.ravel()])
    return samples.reshape(-1, X.shape[1]), origin


def augment(table: pd.DataFrame, columns: list[str], lower: np.ndarray, upper: np.ndarray,
            samples_per_pair: int = 100, neighbours: int = 1, close_factor: float = 1.0,
            group_by: list[str] = ("grasp_kind", "action_kind"), seed: int = 0) -> pd.DataFrame:
    """Interpolated p-tools from ``table`` (one row per p-tool).

    Parameters
    ----------
    table : p-tools with the vector ``columns`` (21 numbers) and the ``group_by`` kind columns
    lower, upper : (21,) valid ranges; samples outside are dropped
    Returns a table with the ``group_by`` and vector columns plus ``parent_a``, ``parent_b``
    (row labels of ``table``) and ``t`` (position between them, 0 = parent_a).
    """
    rng = np.random.default_rng(seed)
    parts = []
    for kinds, group in table.groupby(list(group_by), sort=True):
        X = group[columns].to_numpy(dtype=np.float64)
        pairs = close_pairs(X, neighbours, close_factor)
        samples, origin = interpolate(X, pairs, samples_per_pair, rng)
        inside = ((samples >= lower) & (samples <= upper)).all(axis=1)
        pair = pairs[origin[inside, 0].astype(int)]
        frame = pd.DataFrame(samples[inside], columns=columns)
        frame.insert(0, "t", origin[inside, 1])
        frame.insert(0, "parent_b", group.index.to_numpy()[pair[:, 1]])
        frame.insert(0, "parent_a", group.index.to_numpy()[pair[:, 0]])
        for name, value in zip(group_by, kinds):
            frame.insert(0, name, value)
        parts.append(frame)
    if not parts or not sum(len(f) for f in parts):
        raise PtoolError("augment: no two p-tools of the same part kinds are close enough to "
                         "interpolate between; extract p-tools from more clouds")
    return pd.concat(parts, ignore_index=True)
