"""ptool.learning.gp.TaskFunction against scikit-learn's exact GP and against finite differences."""

import pickle
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

from ptool.errors import PtoolError
from ptool.learning.gp import TaskFunction

D = 21
# one BLAS thread: the tests stay quick when the machine is busy (see TaskFunction n_threads)


def _data(n, d=D, seed=0):
    rng = np.random.default_rng(seed)
    scales = np.geomspace(0.01, 10.0, d)  # mixed units, like a p-tool vector
    U = rng.uniform(-1, 1, size=(n, d))
    y = np.sin(2 * U[:, 0]) + 0.5 * U[:, 1] ** 2 + 0.3 * U[:, 2 % d] * U[:, 3 % d] + 0.05 * rng.standard_normal(n)
    return U * scales + 3.0, 10.0 * y + 4.0


def _sklearn_same(tf, X, y):
    """scikit-learn GP with exactly tf's hyperparameters, no optimisation, same normalisation."""
    sf2 = np.exp(tf.theta_[0])
    ell = np.exp(tf.theta_[1:-1]) * tf.x_scale_  # raw-X units
    sn2 = np.exp(tf.theta_[-1])
    kernel = ConstantKernel(sf2, "fixed") * RBF(ell, "fixed") + WhiteKernel(sn2, "fixed")
    return GaussianProcessRegressor(kernel, alpha=0.0, optimizer=None, normalize_y=True).fit(X, y)


def test_predictions_match_sklearn_at_same_hyperparameters():
    X, y = _data(150)
    Xq, _ = _data(40, seed=1)
    rng = np.random.default_rng(3)
    tf = TaskFunction(n_threads=1,
        optimize=False, signal_variance=1.7, noise_variance=0.03,
        length_scale=rng.uniform(1.0, 8.0, D),
    ).fit(X, y)
    mean, std = tf.predict(Xq, return_std=True)
    ref_mean, ref_std = _sklearn_same(tf, X, y).predict(Xq, return_std=True)
    assert_allclose(mean, ref_mean, atol=1e-6, rtol=0)
    assert_allclose(std, ref_std, atol=1e-6, rtol=0)
    assert np.all(std > 0)
    # mean alone agrees with the mean returned together with std
    assert_array_equal(tf.predict(Xq), mean)


def test_lml_and_gradient_match_sklearn_on_standardised_data():
    X, y = _data(120)
    tf = TaskFunction(n_threads=1, optimize=False).fit(X, y)
    kernel = ConstantKernel() * RBF(np.ones(D)) + WhiteKernel()
    ref = GaussianProcessRegressor(kernel, alpha=0.0, optimizer=None).fit(tf.X_train_, tf.y_train_)
    rng = np.random.default_rng(0)
    for _ in range(3):
        theta = tf.theta_ + rng.normal(0, 0.5, D + 2)
        lml, grad = tf.log_marginal_likelihood(theta, eval_gradient=True)
        ref_lml, ref_grad = ref.log_marginal_likelihood(theta, eval_gradient=True)
        assert_allclose(lml, ref_lml, rtol=1e-10)
        assert_allclose(grad, ref_grad, rtol=1e-7, atol=1e-7 * np.abs(ref_grad).max())


def test_gradient_matches_finite_differences():
    X, y = _data(100, d=6, seed=2)
    tf = TaskFunction(n_threads=1, optimize=False).fit(X, y)
    theta = np.log(np.r_[2.0, [0.7, 1.5, 3.0, 10.0, 0.4, 5.0], 0.02])
    _, grad = tf.log_marginal_likelihood(theta, eval_gradient=True)
    h = 1e-5
    fd = np.empty_like(theta)
    for i in range(len(theta)):
        e = np.zeros_like(theta)
        e[i] = h
        fd[i] = (tf.log_marginal_likelihood(theta + e) - tf.log_marginal_likelihood(theta - e)) / (2 * h)
    assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    # and a wrong gradient would be caught: no component is zero here
    assert np.all(np.abs(fd) > 1e-3)


def test_optimiser_reaches_at_least_sklearns_log_marginal_likelihood():
    X, y = _data(80, d=4, seed=4)
    tf = TaskFunction(n_threads=1, n_restarts=2, random_state=0).fit(X, y)
    b = np.exp(tf._bounds(4))
    kernel = (
        ConstantKernel(1.0, tuple(b[0])) * RBF(np.full(4, 2.0), tuple(b[1])) + WhiteKernel(0.1, tuple(b[-1]))
    )
    Xs = (X - X.mean(0)) / X.std(0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        ref = GaussianProcessRegressor(kernel, alpha=0.0, normalize_y=True, n_restarts_optimizer=2,
                                       random_state=0).fit(Xs, y)
    assert tf.log_marginal_likelihood_value_ >= ref.log_marginal_likelihood_value_ - 1e-6
    # and optimising did something: better than the starting point
    start = TaskFunction(n_threads=1, optimize=False).fit(X, y)
    assert tf.log_marginal_likelihood_value_ > start.log_marginal_likelihood_value_ + 1.0
    assert tf.n_iter_ > 0 and tf.n_fev_ >= tf.n_iter_
    assert len(tf.optimizer_runs_) == 3


def test_warm_start_then_full_data_optimum():
    X, y = _data(150, d=5, seed=5)
    tf = TaskFunction(n_threads=1, warm_start_size=60, random_state=0).fit(X, y)
    run = tf.optimizer_runs_[0]
    assert run["warm_start"]["n_samples"] == 60
    # the final value is the full-data likelihood, higher than at the subset's optimum
    warm_theta = np.array(run["warm_start"]["theta"])
    assert tf.log_marginal_likelihood_value_ > tf.log_marginal_likelihood(warm_theta)
    assert_allclose(tf.log_marginal_likelihood(), tf.log_marginal_likelihood_value_, rtol=1e-12)
    cold = TaskFunction(n_threads=1, random_state=0).fit(X, y)
    assert "warm_start" not in cold.optimizer_runs_[0]
    assert tf.log_marginal_likelihood_value_ >= cold.log_marginal_likelihood_value_ - 0.5


def test_invariant_to_input_units():
    X, y = _data(60, d=5, seed=6)
    Xq, _ = _data(10, d=5, seed=7)
    a = TaskFunction(n_threads=1, random_state=0).fit(X, y)
    s = np.array([1000.0, 0.001, 1.0, 7.0, 2.0])
    b = TaskFunction(n_threads=1, random_state=0).fit(X * s, y)
    assert_allclose(a.predict(Xq), b.predict(Xq * s), rtol=1e-6, atol=1e-6)
    assert_allclose(b.length_scale_, a.length_scale_ * s, rtol=1e-6)


def test_save_load_round_trip(tmp_path):
    X, y = _data(90, d=7, seed=8)
    Xq, _ = _data(25, d=7, seed=9)
    tf = TaskFunction(n_threads=1, random_state=0, max_iter=30).fit(X, y)
    path = tf.save(tmp_path / "hammering.npz")
    back = TaskFunction.load(path)
    m1, s1 = tf.predict(Xq, return_std=True)
    m2, s2 = back.predict(Xq, return_std=True)
    assert_array_equal(m1, m2)
    assert_array_equal(s1, s2)
    assert_array_equal(back.theta_, tf.theta_)
    assert back.max_iter == 30
    assert back.log_marginal_likelihood_value_ == tf.log_marginal_likelihood_value_


def _arrays(path):
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def test_load_refuses_bad_files(tmp_path):
    X, y = _data(30, d=3, seed=10)
    good = TaskFunction(n_threads=1, optimize=False).fit(X, y).save(tmp_path / "good.npz")
    arrays = _arrays(good)

    wrong = dict(arrays, X_train=arrays["X_train"][:, :2])
    np.savez(tmp_path / "shape.npz", **wrong)
    with pytest.raises(PtoolError, match=r"shape\.npz.*X_train.*shape"):
        TaskFunction.load(tmp_path / "shape.npz")

    pickled = dict(arrays, theta=np.array([{"evil": 1}, 2], dtype=object))
    np.savez(tmp_path / "pickled.npz", **pickled)
    with pytest.raises(PtoolError, match=r"pickled\.npz.*pickle"):
        TaskFunction.load(tmp_path / "pickled.npz")

    with open(tmp_path / "plain.pkl", "wb") as fh:
        pickle.dump({"theta": arrays["theta"]}, fh)
    with pytest.raises(PtoolError, match=r"plain\.pkl.*not an \.npz"):
        TaskFunction.load(tmp_path / "plain.pkl")

    missing = {k: v for k, v in arrays.items() if k != "y_train"}
    np.savez(tmp_path / "missing.npz", **missing)
    with pytest.raises(PtoolError, match=r"missing\.npz.*missing.*y_train"):
        TaskFunction.load(tmp_path / "missing.npz")

    nan = dict(arrays, x_scale=np.full_like(arrays["x_scale"], np.nan))
    np.savez(tmp_path / "nan.npz", **nan)
    with pytest.raises(PtoolError, match=r"nan\.npz.*NaN"):
        TaskFunction.load(tmp_path / "nan.npz")

    with pytest.raises(PtoolError, match="no such"):
        TaskFunction.load(tmp_path / "absent.npz")


def test_user_errors():
    X, y = _data(20, d=3)
    with pytest.raises(PtoolError, match="NaN"):
        TaskFunction(n_threads=1).fit(np.where(X > 3.5, np.nan, X), y)
    with pytest.raises(PtoolError, match="samples"):
        TaskFunction(n_threads=1).fit(X, y[:-1])
    tf = TaskFunction(n_threads=1, optimize=False).fit(X, y)
    with pytest.raises(PtoolError, match="features"):
        tf.predict(X[:, :2])
    with pytest.raises(PtoolError, match="not fitted"):
        TaskFunction(n_threads=1).predict(X)


def test_saving_the_same_model_twice_gives_identical_bytes(tmp_path):
    import time

    rng = np.random.default_rng(3)
    X = rng.random((30, 4))
    model = TaskFunction(optimize=False).fit(X, X.sum(axis=1))
    model.save(tmp_path / "a.npz")
    time.sleep(2.1)  # zip timestamps have 2 s resolution: np.savez would differ now
    model.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()
