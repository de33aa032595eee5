"""Balancing: equal shares when possible; scarce ratings give all they have and the others
share the rest, so the set keeps its size."""
import numpy as np

from ptool.learning.balance import balanced_quota, balanced_selection, is_balanced


def test_equal_shares_when_every_rating_has_enough():
    assert balanced_quota(np.array([900, 3000, 400, 5000]), 1000).tolist() == [250] * 4
    assert balanced_quota(np.array([900, 3000, 400, 5000]), 1002).tolist() == [251, 251, 250, 250]


def test_scarce_ratings_give_all_and_the_others_share_the_rest():
    assert balanced_quota(np.array([100, 3000, 40, 5000]), 1000).tolist() == [100, 430, 40, 430]
    assert balanced_quota(np.array([0, 300, 40, 500]), 300).tolist() == [0, 130, 40, 130]
    assert balanced_quota(np.array([3, 1, 0, 2]), 300).tolist() == [3, 1, 0, 2]
    assert balanced_quota(np.array([0, 0, 0, 0]), 300).tolist() == [0, 0, 0, 0]


def test_selection_is_balanced_seeded_and_within_candidates():
    rng = np.random.default_rng(0)
    ratings = rng.choice([1, 2, 3, 4], size=5000, p=[0.5, 0.3, 0.05, 0.15])
    chosen = balanced_selection(ratings, 800, seed=1)
    assert len(chosen) == 800 and len(set(chosen)) == 800
    assert is_balanced(ratings[chosen])
    assert not is_balanced(ratings)
    assert (chosen == balanced_selection(ratings, 800, seed=1)).all()


def test_preferred_candidates_come_first_within_each_rating():
    ratings = np.array([1] * 10 + [2] * 10 + [1] * 300 + [2] * 300)
    preferred = np.arange(len(ratings)) < 20
    chosen = balanced_selection(ratings, 40, seed=0, preferred=preferred)
    assert set(range(20)) <= set(chosen) and np.bincount(ratings[chosen]).tolist() == [0, 20, 20]
    assert set(balanced_selection(ratings, 10, seed=0, preferred=preferred)) < set(range(20))
