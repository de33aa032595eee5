"""Task function: exact Gaussian-process regression with an ARD squared-exponential kernel.

The model is

    y = f(x) + eps,   f ~ GP(0, k),   eps ~ N(0, noise_variance),
    k(x, x') = signal_variance * exp(-0.5 * sum_d (x_d - x'_d)^2 / l_d^2),

fitted on standardised inputs (each column of X and y scaled to zero mean and unit variance
inside the estimator). The hyperparameters (signal variance, one length-scale per input, noise
variance) maximise the exact log marginal likelihood of the whole training set, optimised over
their logarithms with L-BFGS-B.

Why this is fast
----------------
scikit-learn's ``GaussianProcessRegressor`` builds the gradient of the log marginal likelihood
from an ``(n, n, n_params)`` array of kernel derivatives; for 2000 x 21 points that is 700 MB and
minutes per fit. Here every optimiser step costs one Cholesky factorisation (LAPACK ``dpotrf``),
one inverse from that factor (``dpotri``) and one symmetric matrix product (``dsymm``), all in
place in two preallocated ``(n, n)`` float64 buffers.

The gradient with respect to ``log l_d`` is ``0.5 * sum_ij M_ij (x_id - x_jd)^2 / l_d^2`` with
``M = (alpha alpha^T - K^-1) * K_f`` (element-wise; ``K_f`` the noise-free kernel). Instead of
forming ``(x_id - x_jd)^2`` per dimension (the obvious way, one ``(n, n)`` buffer and pass per
input) we expand the square: with ``z = x / l`` and ``M`` symmetric,

    sum_ij M_ij (z_id - z_jd)^2 = 2 * sum_i z_id^2 r_i - 2 * z_d^T (M z)_d,   r = M 1,

so all 21 length-scale gradients come from one ``dsymm`` of ``M`` with the ``(n, d + 1)`` matrix
``[z, 1]``: O(n^2 d) flops through BLAS and no per-dimension ``(n, n)`` pass. The test suite checks
the result against finite differences and against scikit-learn's own gradient.

Memory: two ``(n, n)`` float64 buffers while fitting (400 MB at n = 5000), one ``(n, n)``
Cholesky factor kept for predictive standard deviations.

Saved models are one ``.npz`` file of plain arrays plus a JSON header (no pickle). Loading
one factorises its kernel matrix (about a second at n = 5000), so the factor and ``alpha`` are
kept in a cache folder (``$PTOOL_CACHE_DIR``, else ``~/.cache/ptool``; 200 MB per model at
n = 5000) under the sha256 of the model file, and later loads read them instead.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import zipfile
from pathlib import Path
from contextlib import nullcontext

import numpy as np
from scipy.linalg import blas, lapack, solve_triangular
from scipy.optimize import minimize

from ptool.errors import PtoolError
from ptool.io import atomic_write

__all__ = ["TaskFunction"]

_FORMAT = "ptool.TaskFunction"
_FORMAT_VERSION = 1
_LOG_2PI = math.log(2.0 * math.pi)
_LBFGS_MEMORY = 30  # L-BFGS-B corrections kept: > n_params halves the steps vs the default 10
_BLOCK_ROWS = 512  # row block for element-wise passes (bounds temporaries to 512 x n)


def _write_npz(path, arrays):
    """An ``.npz`` that ``np.load`` reads, with fixed entry timestamps (``np.savez`` stamps the
    current time), so the same model always gives the same bytes; written atomically."""
    with atomic_write(path) as tmp, zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_STORED) as archive:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(array), allow_pickle=False)


def _check_X(X, name="X"):
    try:
        X = np.asarray(X, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise PtoolError(f"{name} must be a numeric array of shape (n_samples, n_features): {exc}") from None
    if X.ndim != 2:
        raise PtoolError(f"{name} must be 2-D (n_samples, n_features); got shape {X.shape}")
    if X.shape[0] == 0 or X.shape[1] == 0:
        raise PtoolError(f"{name} is empty (shape {X.shape}); give at least one sample and one feature")
    if not np.all(np.isfinite(X)):
        raise PtoolError(f"{name} contains NaN or infinite values; drop or impute those rows first")
    return X


def _check_y(y, n):
    try:
        y = np.asarray(y, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise PtoolError(f"y must be a numeric 1-D array: {exc}") from None
    if y.ndim == 2 and y.shape[1] == 1:
        y = y[:, 0]
    if y.ndim != 1:
        raise PtoolError(f"y must be 1-D (n_samples,); got shape {y.shape}")
    if y.shape[0] != n:
        raise PtoolError(f"X has {n} samples but y has {y.shape[0]}; they must match")
    if not np.all(np.isfinite(y)):
        raise PtoolError("y contains NaN or infinite values (failed simulations?); drop those samples first")
    return y


def _scale(v):
    """Standard deviation with zero replaced by one (constant columns stay constant)."""
    s = np.std(v, axis=0)
    return np.where(s > 0, s, 1.0)


def _unpack(theta, d):
    theta = np.asarray(theta, dtype=np.float64)
    return math.exp(theta[0]), np.exp(theta[1 : d + 1]), math.exp(theta[d + 1])


def _kernel_into(out, Z, sf2):
    """out <- sf2 * exp(-0.5 * ||z_i - z_j||^2) for the rows of Z (already divided by l)."""
    n = Z.shape[0]
    log_sf2 = math.log(sf2)
    half_sq = 0.5 * np.einsum("ij,ij->i", Z, Z)
    np.dot(Z, Z.T, out=out)  # z_i . z_j
    out -= (half_sq - log_sf2)[:, None]
    out -= half_sq[None, :]  # log sf2 - 0.5 ||z_i - z_j||^2
    np.minimum(out, log_sf2, out=out)  # rounding can push it slightly above
    out.flat[:: n + 1] = log_sf2
    np.exp(out, out=out)
    return out


class _Workspace:
    """Preallocated buffers and the log marginal likelihood with its gradient."""

    def __init__(self, X, y):
        self.X = np.ascontiguousarray(X)
        self.y = np.ascontiguousarray(y)
        n, d = X.shape
        self.n, self.d = n, d
        self.Kf = np.empty((n, n))
        self.K = np.empty((n, n))
        self.B = np.empty((n, d + 1), order="F")
        self.n_eval = 0

    def lml(self, theta, eval_gradient=True):
        """Log marginal likelihood (and gradient w.r.t. theta) or (-inf, None) if K is not PD."""
        self.n_eval += 1
        n, d = self.n, self.d
        sf2, ell, sn2 = _unpack(theta, d)
        Z = self.X / ell
        Kf = _kernel_into(self.Kf, Z, sf2)
        K = self.K
        np.copyto(K, Kf)
        K.flat[:: n + 1] += sn2
        # K is symmetric, so its transpose is the same matrix in Fortran order: LAPACK works in
        # place. Fortran "upper" of K.T is the C lower triangle of K.
        U, info = lapack.dpotrf(K.T, lower=0, overwrite_a=1, clean=0)
        if info != 0:
            return -np.inf, (np.zeros(d + 2) if eval_gradient else None)
        diag = np.diagonal(U)
        alpha, info = lapack.dpotrs(U, self.y, lower=0)
        lml = -0.5 * float(self.y @ alpha) - float(np.sum(np.log(diag))) - 0.5 * n * _LOG_2PI
        if not eval_gradient:
            return lml, None
        Kinv, info = lapack.dpotri(U, lower=0, overwrite_c=1)  # in place, one triangle valid
        if info != 0:
            return -np.inf, np.zeros(d + 2)
        tr_Kinv = float(np.trace(Kinv))
        # M = (alpha alpha^T - K^-1) * Kf, in place in K's buffer; only the C lower triangle
        # (where dpotri left K^-1) is computed, by blocks of rows up to the diagonal.
        for i0 in range(0, n, _BLOCK_ROWS):
            i1 = min(n, i0 + _BLOCK_ROWS)
            blk = K[i0:i1, :i1]
            np.subtract(np.multiply.outer(alpha[i0:i1], alpha[:i1]), blk, out=blk)
            blk *= Kf[i0:i1, :i1]
        B = self.B
        B[:, :d] = Z
        B[:, d] = 1.0
        MB = blas.dsymm(1.0, K.T, B, side=0, lower=0)  # M @ [Z, 1], reads the valid triangle
        r = MB[:, d]
        grad = np.empty(d + 2)
        grad[0] = 0.5 * float(np.sum(r))  # 0.5 * sum(W * Kf)
        grad[1 : d + 1] = (Z * Z).T @ r - np.einsum("ij,ij->j", Z, MB[:, :d])
        grad[d + 1] = 0.5 * sn2 * (float(alpha @ alpha) - tr_Kinv)
        return lml, grad


def _factorise(X, y, theta):
    """Upper Cholesky factor U (K = U^T U, Fortran order) and alpha = K^-1 y at theta."""
    n, d = X.shape
    sf2, ell, sn2 = _unpack(theta, d)
    K = _kernel_into(np.empty((n, n)), X / ell, sf2)
    K.flat[:: n + 1] += sn2
    U, info = lapack.dpotrf(K.T, lower=0, overwrite_a=1, clean=1)
    if info != 0:
        raise PtoolError(
            "the kernel matrix is not positive definite at these hyperparameters "
            "(duplicate samples with a tiny noise variance?); raise noise_variance_bounds[0]"
        )
    alpha, _ = lapack.dpotrs(U, y, lower=0)
    return U, alpha


CACHE_ENV = "PTOOL_CACHE_DIR"


def _cache_files(key: str) -> tuple[Path, Path]:
    folder = Path(os.environ.get(CACHE_ENV) or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "ptool"))
    return folder / f"gp-factor-{key}.U.npy", folder / f"gp-factor-{key}.alpha.npy"


def _cached_factorise(X, y, theta, key: str):
    """`_factorise`, through the cache file of the model whose bytes hash to ``key``. A missing,
    unreadable or mismatched cache file is recomputed; a cache that cannot be written is skipped."""
    paths = _cache_files(key)
    n = len(y)
    try:  # U memory-mapped: a prediction reads only the pages it needs
        U, alpha = (np.load(p, mmap_mode="r", allow_pickle=False) for p in paths)
        if U.shape == (n, n) and alpha.shape == (n,) and U.dtype == alpha.dtype == np.float64 \
                and U.flags.f_contiguous:
            return U, np.array(alpha)
    except (OSError, ValueError):
        pass
    U, alpha = _factorise(X, y, theta)
    try:
        paths[0].parent.mkdir(parents=True, exist_ok=True)
        for path, array in zip(paths, (U, alpha)):
            with atomic_write(path) as tmp:
                np.save(tmp, array, allow_pickle=False)
    except (OSError, PtoolError):
        pass
    return U, alpha


def _threads(n_threads):
    if n_threads is None:
        return nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=int(n_threads), user_api="blas")


class TaskFunction:
    """Exact GP regression (ARD squared-exponential kernel plus noise) for one task.

    Parameters
    ----------
    signal_variance : float
        Initial signal variance, in units of the standardised target (1 = var(y)).
    length_scale : float or array of shape (n_features,) or None
        Initial length-scales in units of each input's standard deviation. None means
        ``sqrt(n_features)`` for every input (a kernel neither flat nor diagonal on standardised data).
    noise_variance : float
        Initial noise variance, in units of the standardised target.
    signal_variance_bounds, length_scale_bounds, noise_variance_bounds : (float, float)
        Bounds of the optimisation, same units as the initial values.
    optimize : bool
        If False keep the initial hyperparameters (no optimisation).
    n_restarts : int
        Extra optimiser runs from log-uniform random starts inside the bounds; the best is kept.
    max_iter : int
        Maximum L-BFGS-B iterations per run.
    warm_start_size : int or None
        When the training set is larger than this, each run first maximises the log marginal
        likelihood of a random subset of this many samples, then continues from that optimum on
        the whole training set. The result is still a maximum of the exact likelihood of all
        samples (the subset only chooses where the full-data optimiser starts); it cuts the
        number of full-data steps, each of which costs O(n^3). None or 0 disables it. Measured on
        the benchmark's problem (bench/bench_gp.py): at n = 5000 the warm start reached LML 3410
        in 34 full-data steps (89 CPU-s) where a cold start stopped at a far worse optimum (LML
        2372, 63 steps, 210 CPU-s, test RMSE 0.130 vs 0.104); at n = 2000 it ended slightly
        lower than a cold start (835.2 vs 843.9) for the same CPU. Use n_restarts, or compare
        with warm_start_size=None, when the last nats matter.
    random_state : int, numpy.random.Generator or None
        Seed of the restart starts.
    n_threads : int or None
        BLAS threads during fit and predict (None leaves the BLAS default, one per core). On a
        machine whose cores are already busy (parallel simulations, other fits) use 1:
        OpenBLAS threads that must share cores with other work wait on each other, and a fit was
        measured 50-100x slower that way (n = 500 on 2 cores at load 7).

    Attributes
    ----------
    theta_ : ndarray of shape (n_features + 2,)
        Fitted ``[log signal_variance, log l_1 .. log l_d, log noise_variance]`` in standardised
        units (the same order and meaning as scikit-learn's
        ``ConstantKernel() * RBF(l) + WhiteKernel()`` on standardised X with ``normalize_y=True``).
    signal_variance_, length_scale_, noise_variance_
        Fitted hyperparameters in the original units of X and y.
    log_marginal_likelihood_value_ : float
        Exact log marginal likelihood of the standardised training targets at ``theta_``.
    n_iter_, n_fev_ : int
        Optimiser iterations and function evaluations of the best run.
    optimizer_runs_ : list of dict
        One entry per run: start, warm start (if any), final theta and log marginal likelihood,
        iterations, evaluations and L-BFGS-B's message. "ABNORMAL" (line search failed) is
        usual at the end of a large fit: the likelihood of thousands of points is only accurate
        to about 1e-6, so the last steps cannot be told apart; the point reached is kept.
    X_train_, y_train_ : ndarray
        Standardised training inputs and targets.
    x_mean_, x_scale_, y_mean_, y_scale_
        The standardisation.
    n_features_in_ : int
    """

    def __init__(
        self,
        signal_variance=1.0,
        length_scale=None,
        noise_variance=0.1,
        signal_variance_bounds=(1e-5, 1e5),
        length_scale_bounds=(1e-2, 1e5),
        noise_variance_bounds=(1e-6, 1e1),
        optimize=True,
        n_restarts=0,
        max_iter=1000,
        warm_start_size=1000,
        random_state=None,
        n_threads=None,
    ):
        self.signal_variance = signal_variance
        self.length_scale = length_scale
        self.noise_variance = noise_variance
        self.signal_variance_bounds = signal_variance_bounds
        self.length_scale_bounds = length_scale_bounds
        self.noise_variance_bounds = noise_variance_bounds
        self.optimize = optimize
        self.n_restarts = n_restarts
        self.max_iter = max_iter
        self.warm_start_size = warm_start_size
        self.random_state = random_state
        self.n_threads = n_threads

    # -- scikit-learn style -------------------------------------------------------------------
    def get_params(self, deep=True):
        names = (
            "signal_variance length_scale noise_variance signal_variance_bounds length_scale_bounds "
            "noise_variance_bounds optimize n_restarts max_iter warm_start_size random_state n_threads"
        ).split()
        return {k: getattr(self, k) for k in names}

    def set_params(self, **params):
        valid = self.get_params()
        for k, v in params.items():
            if k not in valid:
                raise PtoolError(f"TaskFunction has no parameter {k!r}; valid: {sorted(valid)}")
            setattr(self, k, v)
        return self

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"TaskFunction({args})"

    # -- fitting --------------------------------------------------------------------------------
    def _initial_theta(self, d):
        ls = math.sqrt(d) if self.length_scale is None else self.length_scale
        ls = np.broadcast_to(np.asarray(ls, dtype=np.float64), (d,)) if np.ndim(ls) == 0 else np.asarray(ls, float)
        if ls.shape != (d,):
            raise PtoolError(f"length_scale must be a scalar or have {d} entries; got shape {ls.shape}")
        vals = np.concatenate([[self.signal_variance], ls, [self.noise_variance]])
        if not np.all(np.isfinite(vals)) or np.any(vals <= 0):
            raise PtoolError("initial signal_variance, length_scale and noise_variance must be positive")
        return np.log(vals)

    def _bounds(self, d):
        out = []
        for name, b, k in (
            ("signal_variance_bounds", self.signal_variance_bounds, 1),
            ("length_scale_bounds", self.length_scale_bounds, d),
            ("noise_variance_bounds", self.noise_variance_bounds, 1),
        ):
            lo, hi = (float(v) for v in b)
            if not (0 < lo <= hi < np.inf):
                raise PtoolError(f"{name} must be (low, high) with 0 < low <= high; got {b!r}")
            out += [(math.log(lo), math.log(hi))] * k
        return np.array(out)

    def fit(self, X, y):
        """Standardise X and y, maximise the exact log marginal likelihood, factorise K.

        Parameters
        ----------
        X : array of shape (n_samples, n_features)
            P-tool vectors (any units; standardised internally).
        y : array of shape (n_samples,)
            Task scores.

        Returns
        -------
        self
        """
        X = _check_X(X)
        y = _check_y(y, X.shape[0])
        if X.shape[0] < 2:
            raise PtoolError("fitting a task function needs at least 2 samples")
        n, d = X.shape
        self.n_features_in_ = d
        self.x_mean_ = X.mean(axis=0)
        self.x_scale_ = _scale(X)
        self.y_mean_ = float(y.mean())
        self.y_scale_ = float(_scale(y))
        Xs = (X - self.x_mean_) / self.x_scale_
        ys = (y - self.y_mean_) / self.y_scale_
        theta0 = np.clip(self._initial_theta(d), *self._bounds(d).T)
        bounds = self._bounds(d)
        rng = np.random.default_rng(self.random_state)
        with _threads(self.n_threads):
            if self.optimize:
                ws = _Workspace(Xs, ys)
                starts = [theta0] + [rng.uniform(bounds[:, 0], bounds[:, 1]) for _ in range(int(self.n_restarts))]
                m = int(self.warm_start_size or 0)
                sub = None
                if 0 < m < n:
                    idx = np.sort(rng.choice(n, size=m, replace=False))
                    sub = _Workspace(Xs[idx], ys[idx])
                runs = []
                for start in starts:
                    run = {"start": start.tolist()}
                    if sub is not None:
                        res = self._minimize(sub, start, bounds)
                        run["warm_start"] = {"n_samples": m, "theta": res.x.tolist(),
                                             "log_marginal_likelihood": float(-res.fun),
                                             "n_iter": int(res.nit), "n_fev": int(res.nfev)}
                        start = res.x
                    res = self._minimize(ws, start, bounds)
                    run.update(theta=res.x.tolist(), log_marginal_likelihood=float(-res.fun),
                               n_iter=int(res.nit), n_fev=int(res.nfev), message=str(res.message))
                    runs.append(run)
                del sub
                del ws
                best = max(runs, key=lambda r: r["log_marginal_likelihood"])
                theta = np.array(best["theta"])
                self.n_iter_ = best["n_iter"]
                self.n_fev_ = best["n_fev"]
                self.optimizer_runs_ = runs
            else:
                theta = theta0
                self.n_iter_ = 0
                self.n_fev_ = 0
                self.optimizer_runs_ = []
            self._set_training(Xs, ys, theta)
        return self

    def _minimize(self, ws, start, bounds):
        def fun(theta):
            lml, grad = ws.lml(theta)
            if not np.isfinite(lml):
                return 1e25, np.zeros_like(theta)
            return -lml, -grad

        return minimize(fun, start, jac=True, method="L-BFGS-B", bounds=bounds,
                        options={"maxiter": int(self.max_iter), "maxcor": _LBFGS_MEMORY})

    def _set_training(self, Xs, ys, theta, cache_key=None):
        self.X_train_ = np.ascontiguousarray(Xs)
        self.y_train_ = np.ascontiguousarray(ys)
        self.theta_ = np.asarray(theta, dtype=np.float64).copy()
        factorise = _factorise if cache_key is None else (
            lambda *a: _cached_factorise(*a, cache_key))
        self._U, self._alpha = factorise(self.X_train_, self.y_train_, self.theta_)
        n = len(ys)
        self.log_marginal_likelihood_value_ = float(
            -0.5 * ys @ self._alpha - np.sum(np.log(np.diagonal(self._U))) - 0.5 * n * _LOG_2PI
        )

    # -- fitted hyperparameters in original units ------------------------------------------------
    def _check_fitted(self):
        if not hasattr(self, "theta_"):
            raise PtoolError("this TaskFunction is not fitted yet; call fit(X, y) or TaskFunction.load(path)")

    @property
    def signal_variance_(self):
        self._check_fitted()
        return math.exp(self.theta_[0]) * self.y_scale_**2

    @property
    def length_scale_(self):
        self._check_fitted()
        return np.exp(self.theta_[1:-1]) * self.x_scale_

    @property
    def noise_variance_(self):
        self._check_fitted()
        return math.exp(self.theta_[-1]) * self.y_scale_**2

    def log_marginal_likelihood(self, theta=None, eval_gradient=False):
        """Exact log marginal likelihood of the standardised training targets at theta.

        Parameters
        ----------
        theta : array of shape (n_features + 2,) or None
            Log hyperparameters in standardised units (None: the fitted ``theta_``).
        eval_gradient : bool
            Also return the gradient with respect to theta.
        """
        self._check_fitted()
        theta = self.theta_ if theta is None else np.asarray(theta, dtype=np.float64)
        if theta.shape != self.theta_.shape:
            raise PtoolError(f"theta must have shape {self.theta_.shape}; got {theta.shape}")
        with _threads(self.n_threads):
            lml, grad = _Workspace(self.X_train_, self.y_train_).lml(theta, eval_gradient)
        return (lml, grad) if eval_gradient else lml

    # -- prediction ------------------------------------------------------------------------------
    def predict(self, X, return_std=False):
        """Predictive mean (and standard deviation, noise included) of the task score.

        Parameters
        ----------
        X : array of shape (n_queries, n_features)
        return_std : bool

        Returns
        -------
        mean : ndarray of shape (n_queries,)
        std : ndarray of shape (n_queries,), only if return_std. It includes the noise
            variance, as scikit-learn's GaussianProcessRegressor does with a WhiteKernel.
        """
        self._check_fitted()
        X = _check_X(X)
        if X.shape[1] != self.n_features_in_:
            raise PtoolError(
                f"X has {X.shape[1]} features but this task function was fitted on {self.n_features_in_}"
            )
        d = self.n_features_in_
        sf2, ell, sn2 = _unpack(self.theta_, d)
        Zt = self.X_train_ / ell
        sq_t = np.einsum("ij,ij->i", Zt, Zt)
        Zq = ((X - self.x_mean_) / self.x_scale_) / ell
        mean = np.empty(len(X))
        std = np.empty(len(X)) if return_std else None
        chunk = max(1, min(len(X), 2_000_000 // max(1, len(Zt))))
        with _threads(self.n_threads):
            for i0 in range(0, len(X), chunk):
                zq = Zq[i0 : i0 + chunk]
                Ks = zq @ Zt.T
                Ks *= 2.0
                Ks -= np.einsum("ij,ij->i", zq, zq)[:, None]
                Ks -= sq_t[None, :]
                np.minimum(Ks, 0.0, out=Ks)
                Ks *= 0.5
                np.exp(Ks, out=Ks)
                Ks *= sf2
                mean[i0 : i0 + chunk] = Ks @ self._alpha
                if return_std:
                    V = solve_triangular(self._U, Ks.T, trans="T", lower=False, check_finite=False)
                    var = sf2 + sn2 - np.einsum("ij,ij->j", V, V)
                    std[i0 : i0 + chunk] = np.sqrt(np.maximum(var, 0.0))
        mean = mean * self.y_scale_ + self.y_mean_
        if return_std:
            return mean, std * self.y_scale_
        return mean

    # -- persistence -----------------------------------------------------------------------------
    def save(self, path):
        """Write the fitted model to one ``.npz`` file (plain float arrays plus a JSON header)."""
        self._check_fitted()
        path = os.fspath(path)
        meta = {
            "format": _FORMAT,
            "version": _FORMAT_VERSION,
            "n_samples": int(self.X_train_.shape[0]),
            "n_features": int(self.n_features_in_),
            "params": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.get_params().items()
                       if k not in ("random_state", "length_scale")},
            "n_iter": int(self.n_iter_),
            "n_fev": int(self.n_fev_),
            "log_marginal_likelihood": self.log_marginal_likelihood_value_,
        }
        arrays = {"meta": np.array(json.dumps(meta)), "theta": self.theta_,
                  "X_train": self.X_train_, "y_train": self.y_train_, "x_mean": self.x_mean_,
                  "x_scale": self.x_scale_, "y_mean": np.array(self.y_mean_),
                  "y_scale": np.array(self.y_scale_)}
        _write_npz(path, arrays)
        return path

    @classmethod
    def load(cls, path):
        """Read a model written by :meth:`save`; refuses anything else (never unpickles).

        Raises
        ------
        PtoolError
            If the file is missing, not an npz of plain arrays, holds a pickle, or has missing
            keys, wrong shapes or non-finite values.
        """
        path = os.fspath(path)

        def bad(problem):
            return PtoolError(f"{path}: not a valid task-function file: {problem}; re-save it with TaskFunction.save")

        if not os.path.isfile(path):
            raise PtoolError(f"{path}: no such task-function file")
        if not zipfile.is_zipfile(path):
            raise bad("not an .npz archive (a pickle or some other format)")
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {}
                for k in z.files:
                    try:
                        arrays[k] = z[k]
                    except ValueError as exc:
                        raise bad(f"entry {k!r} holds pickled Python objects, which are refused ({exc})") from None
        except PtoolError:
            raise
        except Exception as exc:  # corrupt zip, bad npy header, ...
            raise bad(f"cannot read it as .npz ({type(exc).__name__}: {exc})") from None

        required = ("meta", "theta", "X_train", "y_train", "x_mean", "x_scale", "y_mean", "y_scale")
        missing = [k for k in required if k not in arrays]
        if missing:
            raise bad(f"missing entries {missing}")
        extra = sorted(set(arrays) - set(required))
        if extra:
            raise bad(f"unexpected entries {extra}")
        meta_arr = arrays["meta"]
        if meta_arr.shape != () or meta_arr.dtype.kind != "U":
            raise bad("entry 'meta' must be one JSON string")
        try:
            meta = json.loads(str(meta_arr))
        except json.JSONDecodeError as exc:
            raise bad(f"entry 'meta' is not JSON ({exc})") from None
        if not isinstance(meta, dict) or meta.get("format") != _FORMAT:
            raise bad(f"header format is not {_FORMAT!r}")
        if meta.get("version") != _FORMAT_VERSION:
            raise bad(f"format version {meta.get('version')!r}, expected {_FORMAT_VERSION}")
        try:
            n, d = int(meta["n_samples"]), int(meta["n_features"])
        except (KeyError, TypeError, ValueError):
            raise bad("header lacks integer n_samples / n_features") from None
        shapes = {
            "theta": (d + 2,), "X_train": (n, d), "y_train": (n,), "x_mean": (d,), "x_scale": (d,),
            "y_mean": (), "y_scale": (),
        }
        for k, shape in shapes.items():
            a = arrays[k]
            if a.dtype != np.float64:
                raise bad(f"entry {k!r} has dtype {a.dtype}, expected float64")
            if a.shape != shape:
                raise bad(f"entry {k!r} has shape {a.shape}, expected {shape} (n_samples={n}, n_features={d})")
            if not np.all(np.isfinite(a)):
                raise bad(f"entry {k!r} contains NaN or infinite values")
        if n < 1 or d < 1:
            raise bad(f"n_samples={n}, n_features={d}")
        if np.any(arrays["x_scale"] <= 0) or arrays["y_scale"] <= 0:
            raise bad("scales must be positive")

        params = meta.get("params", {})
        obj = cls()
        valid = obj.get_params()
        for k, v in params.items():
            if k in valid:
                setattr(obj, k, tuple(v) if isinstance(v, list) else v)
        obj.n_features_in_ = d
        obj.x_mean_ = arrays["x_mean"]
        obj.x_scale_ = arrays["x_scale"]
        obj.y_mean_ = float(arrays["y_mean"])
        obj.y_scale_ = float(arrays["y_scale"])
        obj.n_iter_ = int(meta.get("n_iter", 0))
        obj.n_fev_ = int(meta.get("n_fev", 0))
        obj.optimizer_runs_ = []
        with open(path, "rb") as fh:
            key = hashlib.file_digest(fh, "sha256").hexdigest()
        with _threads(obj.n_threads):
            obj._set_training(arrays["X_train"], arrays["y_train"], arrays["theta"], key)
        return obj
