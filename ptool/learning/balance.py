"""Balance a training set across ratings 1-4 (paper, Section IV-C).

Candidates are rated by a first task function; the balanced subset takes the same number of
p-tools from every rating, so that no rating holds more than 5 % more than another
(`is_balanced`). Where a rating has too few candidates for its share, it gives all it has and
its shortfall is shared among the other ratings (water-filling), so the set still reaches its
target size; the learning report shows how far from balanced it ended.
"""
import numpy as np

RATINGS = (1, 2, 3, 4)


def balanced_quota(available: np.ndarray, target: int) -> np.ndarray:
    """How many p-tools to take per rating: (4,) ints summing to min(target, available.sum()).

    Equal shares of ``target`` where every rating has that many candidates; otherwise the
    scarce ratings give all they have and the others share the rest equally.
    """
    available = np.asarray(available, dtype=np.int64)
    quota = np.zeros(len(available), dtype=np.int64)
    left, open_ = min(int(target), int(available.sum())), np.flatnonzero(available > 0)
    while left > 0 and len(open_):
        share = np.full(len(open_), left // len(open_))
        share[: left % len(open_)] += 1
        take = np.minimum(share, available[open_] - quota[open_])
        quota[open_] += take
        left -= int(take.sum())
        open_ = open_[quota[open_] < available[open_]]
    return quota


def balanced_selection(ratings: np.ndarray, target: int, seed: int = 0,
                       preferred: np.ndarray | None = None) -> np.ndarray:
    """Indices into ``ratings`` (n,) of a balanced subset of at most ``target`` p-tools,
    returned sorted. Within each rating the ``preferred`` candidates ((n,) bool, e.g. p-tools
    whose ratings were simulated, not predicted) are taken first, each group in a seeded
    random order."""
    ratings = np.asarray(ratings)
    preferred = np.zeros(len(ratings), bool) if preferred is None else np.asarray(preferred, bool)
    rng = np.random.default_rng(seed)
    pools = [np.flatnonzero(ratings == r) for r in RATINGS]
    quota = balanced_quota(np.array([len(p) for p in pools]), target)
    chosen = [np.concatenate([rng.permutation(pool[preferred[pool]]),
                              rng.permutation(pool[~preferred[pool]])])[:q]
              for pool, q in zip(pools, quota)]
    return np.sort(np.concatenate(chosen))


def is_balanced(ratings: np.ndarray, tolerance: float = 0.05) -> bool:
    """True when no rating holds more than ``tolerance`` more p-tools than another."""
    counts = np.array([(np.asarray(ratings) == r).sum() for r in RATINGS])
    rounding = counts.max() - counts.min() <= 1  # an odd target cannot split evenly
    return bool(rounding or counts.max() <= np.floor(counts.min() * (1 + tolerance)))
