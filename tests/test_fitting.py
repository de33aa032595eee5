import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ptool.geometry import fitting
from ptool.geometry.fitting import MIN_HALF_THICKNESS_M, fit_error, fit_superquadric, surface_distance
from ptool.geometry.superquadric import Superquadric, sample_superquadric


def noisy_sample(sq, n=1000, noise=0.01, seed=0):
    """Surface points of ``sq`` with Gaussian noise of ``noise`` x its largest half-extent."""
    points = sample_superquadric(sq, n, seed)
    return points + np.random.default_rng(seed + 1).normal(size=points.shape) * noise * sq.scale.max()


def placed(kind, scale, shape, taper=(0.0, 0.0), seed=0):
    rotation = Rotation.random(random_state=seed).as_matrix()
    center = np.random.default_rng(seed).uniform(-1, 1, 3)
    return Superquadric(kind, scale, shape, taper, rotation, center)


def aligned_taper(fit, truth):
    """The fitted taper with the sign convention of ``truth`` (a z flip negates the taper)."""
    return fit.taper * np.sign(fit.rotation[:, 2] @ truth.rotation[:, 2])


RECOVERY_CASES = [
    ("superquadric", [0.02, 0.03, 0.08], [0.5, 1.0], [0.0, 0.0]),      # rounded cylinder
    ("superquadric", [0.02, 0.025, 0.06], [0.2, 0.5], [0.0, 0.0]),     # boxy
    ("superquadric", [0.015, 0.02, 0.05], [1.2, 0.7], [0.0, 0.0]),     # pinched profile
    ("superquadric", [0.02, 0.03, 0.08], [1.0, 1.0], [0.4, -0.3]),     # tapered ellipsoid
    ("superquadric", [0.015, 0.02, 0.07], [0.3, 1.0], [0.5, 0.5]),     # tapered cylinder
    ("superparaboloid", [0.04, 0.05, 0.03], [0.5, 1.0], [0.0, 0.0]),   # paraboloid bowl
    ("superparaboloid", [0.04, 0.04, 0.02], [0.3, 1.0], [0.0, 0.0]),   # flat-bottomed bowl
    ("superparaboloid", [0.03, 0.035, 0.05], [1.0, 1.0], [0.0, 0.0]),  # cone
]


@pytest.mark.parametrize("case", range(len(RECOVERY_CASES)))
def test_recovers_shapes_under_random_placement_and_1_percent_noise(case):
    kind, scale, shape, taper = RECOVERY_CASES[case]
    truth = placed(kind, scale, shape, taper, seed=case)
    result = fit_superquadric(noisy_sample(truth, seed=case), seed=0)
    assert result.ok, result.reason
    fit = result.sq
    assert fit.kind == kind
    assert abs(fit.rotation[:, 2] @ truth.rotation[:, 2]) > 0.99
    assert_allclose(fit.scale, scale, rtol=0.03)
    assert_allclose(fit.shape, shape, atol=0.1)
    assert_allclose(aligned_taper(fit, truth), taper, atol=0.1)
    if kind == "superparaboloid":  # a bowl's orientation matters: it opens the same way
        assert fit.rotation[:, 2] @ truth.rotation[:, 2] > 0.99
        assert_allclose(fit.center, truth.center, atol=0.002)


def test_fit_does_not_depend_on_the_placement():
    truth = Superquadric("superquadric", [0.02, 0.03, 0.08], [0.4, 0.8])
    points = noisy_sample(truth, seed=3)
    scales = []
    for seed in (10, 11):
        rotation = Rotation.random(random_state=seed).as_matrix()
        result = fit_superquadric(points @ rotation.T + [0.3 * seed, -0.2, 1.0], seed=0)
        scales.append(result.sq.scale)
    assert_allclose(scales[0], scales[1], rtol=0.005)


def test_partial_segment_three_quarters_of_a_cylinder_is_fitted_near_its_points():
    # With a quarter missing the two-way fit error prefers a part hugging the visible points
    # over the true cylinder, so only closeness and the long axis are asserted.
    truth = placed("superquadric", [0.02, 0.02, 0.08], [0.3, 1.0], seed=4)
    points = noisy_sample(truth, 2000, noise=0.003, seed=4)
    visible = points[truth.to_local(points)[:, 0] > -0.01]
    result = fit_superquadric(visible, seed=0)
    assert result.ok
    fit = result.sq
    long_axis = fit.rotation[:, np.argmax(fit.scale)]
    assert abs(long_axis @ truth.rotation[:, 2]) > 0.99
    assert_allclose(fit.scale.max(), 0.08, rtol=0.03)
    assert surface_distance(fit, visible).mean() < 0.002
    assert np.linalg.norm(fit.center - truth.center) < 0.005


def test_thin_blade_with_noise():
    truth = placed("superquadric", [0.001, 0.015, 0.08], [0.1, 0.1], seed=5)
    points = sample_superquadric(truth, 1000, 5)
    points += np.random.default_rng(6).normal(size=points.shape) * 5e-5
    result = fit_superquadric(points, seed=0)
    assert result.ok
    assert_allclose(np.sort(result.sq.scale), [0.001, 0.015, 0.08], rtol=0.06)


def test_zero_thickness_sheet_gets_the_minimum_thickness():
    rng = np.random.default_rng(7)
    sheet = np.column_stack([rng.uniform(-0.01, 0.01, 800), rng.uniform(-0.05, 0.05, 800),
                             np.zeros(800)])
    rotation = Rotation.random(random_state=7).as_matrix()
    result = fit_superquadric(sheet @ rotation.T + [0.2, 0.1, 0.0], seed=0)
    assert result.ok
    assert_allclose(result.sq.scale.min(), MIN_HALF_THICKNESS_M, rtol=0.5)
    # The fitted surface spans the sheet and is as thin as the minimum thickness allows.
    surface = (sample_superquadric(result.sq, 5000, seed=1) - [0.2, 0.1, 0.0]) @ rotation
    half_extent = 0.5 * np.ptp(surface, axis=0)
    assert_allclose(half_extent, [0.01, 0.05, MIN_HALF_THICKNESS_M], rtol=0.15, atol=3e-4)


@pytest.mark.parametrize("points, reason", [
    (np.random.default_rng(0).normal(size=(5, 3)), "too few points"),
    (np.vstack([np.random.default_rng(0).normal(size=(30, 3)), [[np.nan, 0, 0]]]), "NaN"),
    (np.outer(np.linspace(0, 1, 50), [1.0, 2.0, 3.0]) + 0.5, "collinear"),
    (np.ones((40, 3)), "coincide"),
    (np.ones((40, 2)), "shape"),
])
def test_degenerate_segments_give_a_recorded_failure(points, reason):
    result = fit_superquadric(points)
    assert not result.ok
    assert reason in result.reason
    assert result.sq is None and result.error == np.inf


def test_fit_error_is_about_one_for_a_dense_perfect_fit_and_inf_when_far():
    sq = Superquadric("superquadric", [0.01, 0.01, 0.02], [1.0, 1.0])
    points = sample_superquadric(sq, 1000, seed=1)
    assert 1.0 <= fit_error(sq, points) < 1.5
    shifted = Superquadric("superquadric", [0.01, 0.01, 0.02], [1.0, 1.0], center=[0.2, 0, 0])
    assert fit_error(shifted, points) == np.inf


@pytest.mark.parametrize("kind, theta", [
    ("superquadric", [0.02, 0.03, 0.08, 0.7, 1.3, 0.3, -0.2, 0.01, 0.02, 0.03, 0.1, -0.2, 0.3]),
    ("superparaboloid", [0.04, 0.05, 0.03, 0.6, 0.01, 0.02, 0.1, -0.2, 0.3, 0.1]),
])
def test_analytic_jacobian_matches_finite_differences(kind, theta):
    theta = np.array(theta)
    points = np.random.default_rng(1).normal(size=(50, 3)) * 0.05
    frame = Rotation.random(random_state=2).as_matrix()
    _, centre_jac, jacobian = fitting._model(theta, points, frame, kind)
    jac = jacobian()
    assert_allclose(jac[:, -6:-3], centre_jac, rtol=0, atol=0)
    step = 1e-7
    numeric = np.column_stack([
        (fitting._model(theta + step * e, points, frame, kind)[0]
         - fitting._model(theta - step * e, points, frame, kind)[0]) / (2 * step)
        for e in np.eye(len(theta))])
    assert_allclose(jac, numeric, rtol=1e-5, atol=1e-6 * np.abs(numeric).max())


def test_fit_selection_keeps_the_nearest_usable_fit_within_the_tolerance(monkeypatch):
    fits = [("a", 1.0, 0.5), ("b", 1.05, 0.2), ("c", 1.5, 0.1), ("d", float("inf"), 0.0)]
    assert fitting.selected(fits, 1.0)[0] == "b"           # c is beyond 1.1 x the lowest
    monkeypatch.setattr(fitting, "SELECT_TOLERANCE", float("inf"))
    assert fitting.selected(fits, 1.0)[0] == "c"           # d's error is infinite: unusable


def test_an_undefined_fit_error_does_not_make_the_other_fits_unusable(monkeypatch):
    points = sample_superquadric(placed("superquadric", [0.02, 0.03, 0.1], [0.5, 0.5]), 1500, 0)
    real, calls = fitting.fit_error, []
    def first_undefined(sq, pts, seed):    # the first fit's error is NaN, the others' real
        calls.append(sq)
        return float("nan") if len(calls) == 1 else real(sq, pts, seed)
    monkeypatch.setattr(fitting, "fit_error", first_undefined)
    result = fit_superquadric(points, kinds=("superquadric",), seed=0)
    assert len(calls) > 1 and result.ok and np.isfinite(result.error)
