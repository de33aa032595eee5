"""Metric 1, thresholds and their calibration, and the chance baselines."""

import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from ptool.learning.calibration import (
    calibrate_thresholds,
    constant_baseline,
    metric1,
    random_baseline,
    ratings_from_thresholds,
    threshold_candidates,
)
from ptool.errors import PtoolError

# ToolArtec label counts over 50 tools (REFERENCE.md) and Metric 1 of always answering 2.
TOOLARTEC = {
    "hammering": ((19, 22, 5, 4), 0.911),
    "lifting": ((19, 12, 11, 8), 0.862),
    "rolling": ((32, 7, 5, 6), 0.864),
    "cutting": ((15, 10, 11, 14), 0.818),
}


def _labels(counts):
    return np.repeat([1, 2, 3, 4], counts)


@pytest.mark.parametrize("task", sorted(TOOLARTEC))
def test_constant_rating_matches_reference(task):
    counts, expected = TOOLARTEC[task]
    g = _labels(counts)
    # from the counts: squared error of answering 2 is n1*1 + n3*1 + n4*4, out of 50 * 9
    by_hand = (50 * 9 - (counts[0] + counts[2] + 4 * counts[3])) / (50 * 9)
    assert_allclose(constant_baseline(g), by_hand, rtol=1e-12)
    assert round(metric1(np.full(50, 2), g), 3) == expected


def test_constant_mean_over_tasks():
    values = [constant_baseline(_labels(c)) for c, _ in TOOLARTEC.values()]
    assert round(float(np.mean(values)), 3) == 0.864


def test_metric1_extremes_and_errors():
    g = np.array([1, 2, 3, 4])
    assert metric1(g, g) == 1.0
    assert metric1([4, 4, 4, 1], [1, 1, 1, 4]) == 0.0
    assert_allclose(metric1([2], [1]), 8 / 9)
    with pytest.raises(PtoolError):
        metric1([1, 2], [1, 2, 3])
    with pytest.raises(PtoolError):
        metric1([0, 2], [1, 2])
    with pytest.raises(PtoolError):
        metric1([1.5], [1])


def test_ratings_from_thresholds_edges():
    t = (1.0, 2.0, 3.0)
    v = np.array([-5, 0.999, 1.0, 1.5, 2.0, 2.999, 3.0, 100])
    assert_array_equal(ratings_from_thresholds(v, t), [1, 1, 2, 2, 3, 3, 4, 4])
    # the authors' hammering thresholds on nail depths (m)
    assert_array_equal(ratings_from_thresholds([0.001, 0.0035, 0.0042, 0.006], (0.003, 0.004, 0.0044)), [1, 2, 3, 4])
    with pytest.raises(PtoolError):
        ratings_from_thresholds(v, (3.0, 2.0, 1.0))
    with pytest.raises(PtoolError):
        ratings_from_thresholds([np.nan], t)


def test_calibration_recovers_known_thresholds():
    rng = np.random.default_rng(0)
    true = (2.0, 5.0, 7.5)
    n = 120
    best = np.sort(rng.uniform(0.0, 10.0, n))
    labels = ratings_from_thresholds(best, true)
    # each tool has several p-tools; only the best one matters
    values = {f"tool{i}": np.r_[b, b - rng.uniform(0, 3, 5), np.nan] for i, b in enumerate(best)}
    lab = {f"tool{i}": int(r) for i, r in enumerate(labels)}
    cal = calibrate_thresholds(values, lab, steps=100)
    assert cal.metric1 == 1.0
    step = (best.max() - best.min()) / 99
    gap = np.diff(best).max()
    assert_allclose(cal.thresholds, true, atol=step + gap)
    assert_array_equal(ratings_from_thresholds(cal.best_values, cal.thresholds), labels)
    assert cal.rating_counts == tuple(np.bincount(labels, minlength=5)[1:])


def test_calibration_matches_brute_force_with_noisy_labels():
    rng = np.random.default_rng(1)
    best = rng.normal(size=40)
    labels = np.clip(ratings_from_thresholds(best, (-0.5, 0.2, 0.9)) + rng.integers(-1, 2, 40), 1, 4)
    steps = 15
    cal = calibrate_thresholds([[b] for b in best], labels, steps=steps)
    grid = threshold_candidates(best, steps)
    assert len(grid) == steps
    results = []
    for i, j, k in itertools.combinations_with_replacement(range(len(grid)), 3):
        r = ratings_from_thresholds(best, (grid[i], grid[j], grid[k]))
        p = np.bincount(r, minlength=5)[1:] / len(r)
        ent = -np.sum(p[p > 0] * np.log(p[p > 0]))
        results.append((-metric1(r, labels), -ent, (i, j, k)))
    top = min(results, key=lambda t: (round(t[0], 12), round(t[1], 12), t[2]))
    assert_allclose(cal.metric1, -top[0], rtol=1e-12)
    assert_allclose(cal.entropy, -top[1], rtol=1e-9)
    assert_allclose(cal.thresholds, grid[list(top[2])])


def test_threshold_candidates_are_midpoints_and_outer_values():
    grid = threshold_candidates(np.array([0.0, 1.0, 1.0, 3.0]), steps=100)
    assert_allclose(grid, [-3.0, 0.5, 2.0, 6.0])


def test_calibration_one_partition_for_a_clean_split():
    # labels 1,1,4,4: the one perfect partition puts every threshold between the pairs
    cal = calibrate_thresholds([[0.0], [0.1], [0.9], [1.0]], [1, 1, 4, 4], steps=10)
    assert cal.metric1 == 1.0
    assert cal.rating_counts == (2, 0, 0, 2)
    assert_allclose(cal.thresholds, (0.5, 0.5, 0.5))


def test_calibration_can_answer_a_constant_and_rating_one():
    # every tool rated 2: the best answer is the constant 2, which the old grid could not give
    cal = calibrate_thresholds([[0.0], [0.4], [1.0]], [2, 2, 2], steps=10)
    assert cal.metric1 == 1.0 and cal.rating_counts == (0, 3, 0, 0)
    # the lowest tool, labelled 1, gets rating 1 (the old grid's first threshold was its value)
    cal = calibrate_thresholds([[0.0], [0.5], [1.0], [2.0]], [1, 2, 3, 4], steps=10)
    assert cal.metric1 == 1.0 and cal.rating_counts == (1, 1, 1, 1)


def test_calibration_can_require_every_rating():
    values, labels = [[0.0], [0.1], [0.2], [0.3], [0.4], [0.5]], [2, 2, 2, 2, 2, 3]
    assert calibrate_thresholds(values, labels, steps=10).rating_counts == (0, 5, 1, 0)
    cal = calibrate_thresholds(values, labels, steps=10, min_per_rating=1)
    # the lowest tool rated 1 and the highest 4: the cheapest way to reach every rating
    assert cal.rating_counts == (1, 3, 1, 1)
    assert_allclose(cal.thresholds, (0.05, 0.35, 0.45))
    # two tools cannot hold four ratings: nothing is required
    assert calibrate_thresholds([[0.0], [0.1]], [2, 2], steps=10,
                                min_per_rating=1).rating_counts == (0, 2, 0, 0)


def test_calibration_can_require_each_ratings_recall():
    # 3 tools rated 4 whose values sit among the 2s: Metric 1 alone rates none of them 4
    values = [[0.0], [0.1], [0.2], [0.3], [0.4], [0.5], [0.25], [0.35], [0.6]]
    labels = [2, 2, 2, 2, 2, 2, 4, 4, 4]
    free = calibrate_thresholds(values, labels, steps=20)
    cal = calibrate_thresholds(values, labels, steps=20, min_recall=0.5)
    rated = np.asarray(ratings_from_thresholds([v[0] for v in values], cal.thresholds))
    for label in (2, 4):   # every present label: at least half its tools rated with it
        assert np.mean(rated[np.asarray(labels) == label] == label) >= 0.5
    assert cal.metric1 < free.metric1
    # no triple rates every 2 and every 4 right here: nothing is required
    assert calibrate_thresholds(values, labels, steps=20,
                                min_recall=1.0).thresholds == free.thresholds


def test_recall_floor_keeps_the_best_triple_a_brute_force_search_finds():
    rng = np.random.default_rng(5)
    for _ in range(40):
        n = int(rng.integers(8, 30))
        labels = rng.integers(1, 5, n)
        values = labels + rng.normal(0, 1.5, n)
        q = float(rng.choice([0.2, 0.25, 1 / 3, 0.5]))
        grid = threshold_candidates(values, 12)
        best = -1.0
        for a, b, c in itertools.combinations_with_replacement(grid, 3):
            rated = np.asarray(ratings_from_thresholds(values, (a, b, c)))
            if all(np.mean(rated[labels == l] == l) >= q for l in np.unique(labels)):
                best = max(best, metric1(rated, labels))
        cal = calibrate_thresholds([[v] for v in values], labels, steps=12, min_recall=q)
        rated = np.asarray(ratings_from_thresholds(values, cal.thresholds))
        if best < 0:   # no triple meets the floor: the unconstrained search
            assert cal.thresholds == calibrate_thresholds([[v] for v in values], labels,
                                                          steps=12).thresholds
        else:
            assert cal.metric1 == pytest.approx(best)
            assert all(np.mean(rated[labels == l] == l) >= q for l in np.unique(labels))


def test_recall_floor_must_be_a_share():
    with pytest.raises(PtoolError, match="0-1"):
        calibrate_thresholds([[0.0], [1.0]], [1, 2], min_recall=1.5)


def test_calibration_never_worse_than_the_best_constant():
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = int(rng.integers(5, 60))
        best = rng.normal(size=n)
        labels = rng.integers(1, 5, n)
        cal = calibrate_thresholds([[b] for b in best], labels, steps=100)
        assert cal.metric1 >= max(constant_baseline(labels, r) for r in range(1, 5)) - 1e-12
        assert_array_equal(np.bincount(ratings_from_thresholds(best, cal.thresholds), minlength=5)[1:],
                           cal.rating_counts)


def test_calibration_is_fast_for_100_tools():
    import time

    rng = np.random.default_rng(2)
    values = [rng.uniform(0, 1, 12) for _ in range(100)]
    labels = rng.integers(1, 5, 100)
    t0 = time.perf_counter()
    calibrate_thresholds(values, labels, steps=100)
    assert time.perf_counter() - t0 < 30  # generous; typically ~0.05 s (benchmarks measure speed)


def test_calibration_errors():
    with pytest.raises(PtoolError, match="no finite"):
        calibrate_thresholds({"a": [np.nan], "b": [1.0]}, {"a": 1, "b": 2})
    with pytest.raises(PtoolError, match="no label"):
        calibrate_thresholds({"a": [1.0], "b": [2.0]}, {"a": 1})
    with pytest.raises(PtoolError):
        calibrate_thresholds([[1.0], [2.0]], [1, 5])


def test_random_baseline():
    g = _labels((19, 22, 5, 4))
    rb = random_baseline(g, draws=100_000, seed=0)
    # exact expectation over uniform s in 1..4, tool by tool
    s = np.arange(1, 5)
    exact = np.mean([np.mean((9 - (s - gi) ** 2) / 9) for gi in g])
    assert_allclose(rb.mean, exact, atol=1e-3)
    assert 0.02 < rb.std < 0.06
    assert_allclose(rb.p05, rb.mean + 1.645 * rb.std)
    # the paper's ToolArtec hammering figure (0.77, 0.03, 0.82) is for its own draws; ours is close
    assert abs(rb.mean - 0.77) < 0.05
    assert random_baseline(g, draws=1000, seed=3) == random_baseline(g, draws=1000, seed=3)
