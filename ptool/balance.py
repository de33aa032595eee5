"""Balance a training set across ratings 1-4 (paper, Section IV-C).

Candidates are rated by a first task function; a balanced subset keeps about the same number of
p-tools per rating, so that no rating holds more than ``tolerance`` (5 %) more than another.
"""
import numpy as np

RATINGS = (1, 2, 3, 4)


def balanced_quota(available: np.ndarray, target: int, tolerance: float = 0.05) -> np.ndarray:
    """How many p-tools to take per rating: (4,) ints.

    ``available`` (4,) counts candidates per rating. Ratings with no candidate at all are left
    out (nothing can balance them). Each other rating gets an equal share of ``target`` when it
    has that many; otherwise every rating is capped at ``(1 + tolerance)`` times the scarcest
    one, and the total falls short of ``target`` (more candidates are needed).
    """
    available = np.asarray(available, dtype=np.int64)
    present = available > 0
    quota = np.zeros(len(available), dtype=np.int64)
    if not present.any():
        return quota
    k = int(present.sum())
    share = np.full(k, target // k)
    share[: target % k] += 1
    have = available[present]
    if (have >= share).all():
        quota[present] = share
        return quota
    cap = max(int(np.floor(have.min() * (1 + tolerance))), int(have.min()))
    quota[present] = np.minimum(have, np.minimum(share, cap))
    return quota


def balanced_selection(ratings: np.ndarray, target: int, tolerance: float = 0.05,
                       seed: int = 0) -> np.ndarray:
    """Indices into ``ratings`` (n,) of a balanced subset of at most ``target`` p-tools,
    chosen at random (seeded) within each rating, returned sorted."""
    ratings = np.asarray(ratings)
    rng = np.random.default_rng(seed)
    pools = [np.flatnonzero(ratings == r) for r in RATINGS]
    quota = balanced_quota(np.array([len(p) for p in pools]), target, tolerance)
    chosen = [rng.choice(pool, size=q, replace=False) for pool, q in zip(pools, quota)]
    return np.sort(np.concatenate(chosen))


def is_balanced(ratings: np.ndarray, tolerance: float = 0.05) -> bool:
    """True when no rating holds more than ``tolerance`` more p-tools than another."""
    counts = np.array([(np.asarray(ratings) == r).sum() for r in RATINGS])
    rounding = counts.max() - counts.min() <= 1  # an odd target cannot split evenly
    return bool(rounding or counts.max() <= np.floor(counts.min() * (1 + tolerance)))
