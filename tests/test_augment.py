"""Augmentation: samples lie between close neighbours of the same kinds, inside the bounds."""
import numpy as np
import pandas as pd
from numpy.testing import assert_allclose

from ptool.learning.augment import augment, close_pairs

COLUMNS = ["a", "b"]


def table():
    X = np.array([[0.0, 0.0], [0.1, 0.0], [5.0, 5.0], [5.1, 5.0], [9.0, 0.0], [0.0, 0.1]])
    frame = pd.DataFrame(X, columns=COLUMNS, index=[10, 11, 12, 13, 15, 14])
    frame["grasp_kind"] = ["superquadric"] * 5 + ["superparaboloid"]
    frame["action_kind"] = "superquadric"
    return frame


def test_close_pairs_skips_far_neighbours():
    X = np.array([[0.0], [0.1], [5.0], [5.1], [20.0]])
    assert close_pairs(X).tolist() == [[0, 1], [2, 3]]


def test_samples_lie_on_the_segment_between_parents_of_the_same_kinds():
    out = augment(table(), COLUMNS, np.array([-1, -1]), np.array([10, 10]), samples_per_pair=20)
    assert len(out) == 40
    assert set(out.parent_a) == {10, 12} and set(out.parent_b) == {11, 13}
    parents = table()
    a = parents.loc[out.parent_a, COLUMNS].to_numpy()
    b = parents.loc[out.parent_b, COLUMNS].to_numpy()
    assert_allclose(out[COLUMNS].to_numpy(), a + out.t.to_numpy()[:, None] * (b - a))
    assert (out.grasp_kind == "superquadric").all()


def test_bounds_filter_and_seed():
    lower, upper = np.array([-1, -1]), np.array([5.05, 10])
    out = augment(table(), COLUMNS, lower, upper, samples_per_pair=50, seed=3)
    assert (out.a <= 5.05).all() and 50 < len(out) < 100
    again = augment(table(), COLUMNS, lower, upper, samples_per_pair=50, seed=3)
    pd.testing.assert_frame_equal(out, again)
