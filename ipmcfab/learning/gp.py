"""Gaussian-process regression (paper Eqs. 9-11; Rasmussen and Williams 2006, Alg. 2.1).

``GaussianProcess(kernel).fit(X, y)`` learns the kernel's log hyperparameters and the noise
variance by maximising the log marginal likelihood from several starts, then caches the Cholesky
factor ``L_`` and ``alpha_``; ``predict(X)`` gives the posterior mean and standard deviation of
the latent function (noise excluded). A prior mean function ``m(X)`` is subtracted before the fit
and added back to the prediction, which is Eq. 9; with ``m = 0`` it is Eq. 10.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, overload

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import cho_solve, cholesky, solve_triangular
from scipy.optimize import minimize

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.kernels import Kernel, LogNormalPrior

__all__ = ["GaussianProcess", "MeanFunction"]

FloatArray = NDArray[np.float64]
#: A prior mean: inputs (n, d) -> values (n,), in the units of y.
MeanFunction = Callable[[FloatArray], FloatArray]

# Added to the diagonal so that duplicate inputs never make the Cholesky factor fail.
_JITTER = 1e-10
_LOG_2PI = float(np.log(2.0 * np.pi))


def _as_inputs(X: FloatArray, name: str = "X") -> FloatArray:
    X = np.asarray(X, dtype=float)
    if X.ndim == 1:
        X = X[None, :]
    if X.ndim != 2:
        raise OptimizerError(f"{name} must be (n, d), got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise OptimizerError(f"{name} contains NaN or infinite values")
    return X


class GaussianProcess:
    """GP regression with a pluggable kernel, a learned noise variance and a prior mean.

    Args:
        kernel: covariance function (:class:`~ipmcfab.learning.kernels.Kernel`); its current
            hyperparameters are the first start of the likelihood maximisation.
        mean: prior mean ``m(X)`` (n, d) -> (n,); ``None`` is zero.
        noise_variance: initial sigma_w^2 of Eq. 11, in (normalised) output units squared.
        noise_variance_bounds: (lo, hi) of sigma_w^2.
        optimize: learn the hyperparameters in ``fit`` (False keeps the given ones).
        n_restarts: random starts (uniform in the log bounds) besides the kernel's own.
        normalize_y: subtract the mean and divide by the standard deviation of ``y - m(X)``
            before fitting, so the hyperparameter bounds are scale-free.
        seed: seed of the random starts (the same seed and data give the same fit).
        noise_variance_prior: a log-normal prior on sigma_w^2 (None: flat within the bounds).
            With it, or with a kernel whose ``log_prior`` is not flat, ``fit`` maximises the
            log posterior of the hyperparameters (MAP) instead of the likelihood alone.
        mean_scale_prior: if given (and ``mean`` is), the prior mean is ``a m(X) + b`` with
            the scale ``a > 0`` and the offset ``b`` learned with the kernel's hyperparameters
            (MAP). Both are learned in scaled units: ``y`` by its root mean square over the
            observations, ``m`` by its own over the domain (``mean_reference``); this is the
            prior on ``a`` there (1: the model's typical size is the data's, whatever the
            model's units or scale), and ``b ~ N(0, 1)``. The fit starts from the
            least-squares factor ``y ~ a m`` (``b = 0``), which is also what one observation
            gives. Without it the GP models ``y - m`` (Eq. 9).
        mean_reference: ``(mean, spread)`` of ``m`` over the domain (e.g. from a Sobol sample)
            for the standardisation above; default: over the training inputs.
    """

    def __init__(
        self,
        kernel: Kernel,
        mean: MeanFunction | None = None,
        noise_variance: float = 1e-2,
        noise_variance_bounds: tuple[float, float] = (1e-6, 1.0),
        optimize: bool = True,
        n_restarts: int = 3,
        normalize_y: bool = True,
        seed: int = 0,
        noise_variance_prior: LogNormalPrior | None = None,
        mean_scale_prior: LogNormalPrior | None = None,
        mean_reference: tuple[float, float] | None = None,
    ) -> None:
        lo, hi = noise_variance_bounds
        if not (0 < lo < hi):
            raise OptimizerError(f"noise_variance_bounds must satisfy 0 < lo < hi, got {lo}, {hi}")
        if not (noise_variance > 0 and np.isfinite(noise_variance)):
            raise OptimizerError(f"noise_variance must be > 0, got {noise_variance}")
        if n_restarts < 0:
            raise OptimizerError(f"n_restarts must be >= 0, got {n_restarts}")
        self.kernel = kernel
        self.mean = mean
        self.noise_variance = float(noise_variance)
        self.noise_variance_bounds = (float(lo), float(hi))
        self.optimize = optimize
        self.n_restarts = int(n_restarts)
        self.normalize_y = normalize_y
        self.seed = seed
        self.noise_variance_prior = noise_variance_prior
        self.mean_scale_prior = mean_scale_prior if mean is not None else None
        # Number of mean hyperparameters in theta, between the kernel's and the noise.
        self._n_mean = 0 if self.mean_scale_prior is None else 2
        self._m_train = np.zeros(0)
        if mean_reference is not None and not (
            np.isfinite(mean_reference[0]) and mean_reference[1] > 0
        ):
            raise OptimizerError(f"mean_reference must be (finite, > 0), got {mean_reference}")
        self.mean_reference = mean_reference

    # --- likelihood -------------------------------------------------------------------------
    def _prior_mean(self, X: FloatArray) -> FloatArray:
        if self.mean is None:
            return np.zeros(len(X))
        m = np.asarray(self.mean(X), dtype=float).reshape(-1)
        if m.shape != (len(X),) or not np.all(np.isfinite(m)):
            raise OptimizerError("the prior mean function must return (n,) finite values")
        return m

    def _neg_log_posterior(
        self, theta: FloatArray, X: FloatArray, y: FloatArray
    ) -> tuple[float, FloatArray]:
        """What ``fit`` minimises: the negative log marginal likelihood minus the log priors."""
        value, grad = self._neg_lml(theta, X, y)
        p = self.kernel.theta.size
        prior, prior_grad = self.kernel.with_theta(theta[:p]).log_prior()
        grad[:p] -= prior_grad
        value -= prior
        if self.mean_scale_prior is not None:
            scale_prior, scale_grad = self.mean_scale_prior.log_density(theta[p : p + 1])
            shift = float(theta[p + 1])
            value -= scale_prior - 0.5 * shift**2
            grad[p] -= scale_grad[0]
            grad[p + 1] += shift
        if self.noise_variance_prior is not None:
            noise_prior, noise_grad = self.noise_variance_prior.log_density(theta[-1:])
            value -= noise_prior
            grad[-1] -= noise_grad[0]
        return value, grad

    def _neg_lml(self, theta: FloatArray, X: FloatArray, y: FloatArray) -> tuple[float, FloatArray]:
        """Negative log marginal likelihood and its gradient in log space (Alg. 2.1)."""
        p = self.kernel.theta.size
        kernel = self.kernel.with_theta(theta[:p])
        noise = float(np.exp(theta[-1]))
        n = len(X)
        if self._n_mean:
            # y and m are standardised by y's mean and spread: y - (a m + b) in those units.
            y = y - np.exp(theta[p]) * self._m_train - theta[p + 1]
        K = kernel(X, X) + (noise + _JITTER) * np.eye(n)
        try:
            L = cholesky(K, lower=True)  # line 2: L = cholesky(K + sigma_n^2 I)
        except np.linalg.LinAlgError:
            return 1e25, np.zeros_like(theta)
        alpha = cho_solve((L, True), y)  # line 3: alpha = L^T \ (L \ y)
        # line 7: log p(y|X) = -y^T alpha / 2 - sum log L_ii - n/2 log 2 pi
        lml = -0.5 * y @ alpha - np.log(np.diag(L)).sum() - 0.5 * n * _LOG_2PI
        # R&W Eq. 5.9: d lml / d theta_j = tr((alpha alpha^T - K^-1) dK/dtheta_j) / 2
        L_inv = solve_triangular(L, np.eye(n), lower=True)
        W = np.outer(alpha, alpha) - L_inv.T @ L_inv
        # W and every dK/dtheta_j are symmetric, so the trace is a flat dot product.
        mean_grad = np.zeros(0)
        if self._n_mean:
            # d lml / d log a = a m^T alpha; d lml / d b = sum(alpha).
            mean_grad = np.array([np.exp(theta[p]) * (self._m_train @ alpha), alpha.sum()])
        grad = np.concatenate(
            [
                0.5 * (W.reshape(-1) @ kernel.gradient(X).reshape(n * n, -1)),
                mean_grad,
                [0.5 * noise * np.trace(W)],
            ]
        )
        return float(-lml), -grad

    def log_marginal_likelihood(self, theta: FloatArray | None = None) -> float:
        """log p(y | X, theta) of the fitted data (normalised y); ``theta`` defaults to the fit."""
        if not hasattr(self, "X_train_"):
            raise OptimizerError("log_marginal_likelihood needs fit() first")
        theta = self.theta_ if theta is None else np.asarray(theta, dtype=float)
        return -self._neg_lml(theta, self.X_train_, self._y_normalised)[0]

    # --- fit / predict ----------------------------------------------------------------------
    def fit(self, X: FloatArray, y: FloatArray) -> GaussianProcess:
        """Learn hyperparameters (if ``optimize``) and cache the factorisation; returns self.

        Args:
            X: (n, d) training inputs.
            y: (n,) observations.
        """
        X = _as_inputs(X)
        y = np.asarray(y, dtype=float).reshape(-1)
        if y.shape != (len(X),):
            raise OptimizerError(f"y must have one value per row of X ({len(X)}), got {y.shape}")
        if not np.all(np.isfinite(y)):
            raise OptimizerError("y contains NaN or infinite values")
        if len(X) == 0:
            raise OptimizerError("fit needs at least one observation")
        m_train = self._prior_mean(X)
        if self._n_mean:
            offset, scale, m_scale = self._scales_for_learned_mean(y, m_train)
            m_offset = 0.0
        else:
            # The residual y - m is standardised (Eq. 9).
            m_offset, m_scale = 0.0, 1.0
            residual = y - m_train
            offset, scale = 0.0, 1.0
            if self.normalize_y:
                offset = float(residual.mean())
                spread = float(residual.std())
                scale = spread if spread > 1e-12 * max(1.0, abs(offset)) else 1.0
        y_norm = ((y if self._n_mean else y - m_train) - offset) / scale
        self._m_train = (m_train - m_offset) / m_scale
        self._m_standardisation = (m_offset, m_scale)

        mean0 = np.zeros(self._n_mean)
        mean_bounds = np.tile([-np.log(1e4), np.log(1e4)], (self._n_mean, 1))
        if self._n_mean:
            mean_bounds[1] = [-10.0, 10.0]  # b in units of y's scale
            # Start (and, below two observations, stay) at the least-squares factor through
            # the origin, y ~ a m: the premise of a model that is off by a factor.
            mm = float(self._m_train @ self._m_train)
            ratio = float(self._m_train @ y_norm) / mm if mm > 0 else 1.0
            mean0[0] = np.log(ratio) if ratio > 0 else 0.0
        theta0 = np.concatenate([self.kernel.theta, mean0, [np.log(self.noise_variance)]])
        bounds = np.vstack(
            [self.kernel.bounds, mean_bounds, np.log(self.noise_variance_bounds)[None, :]]
        )
        theta0 = np.clip(theta0, bounds[:, 0], bounds[:, 1])
        best_theta = theta0
        if self.optimize and len(X) >= 2:
            rng = np.random.default_rng(self.seed)
            starts = np.vstack(
                [theta0, rng.uniform(bounds[:, 0], bounds[:, 1], (self.n_restarts, len(theta0)))]
            )
            best_value = np.inf
            for start in starts:
                result = minimize(
                    self._neg_log_posterior,
                    start,
                    args=(X, y_norm),
                    jac=True,
                    method="L-BFGS-B",
                    bounds=bounds,
                )
                if result.fun < best_value:
                    best_value, best_theta = float(result.fun), np.asarray(result.x)

        self.theta_ = best_theta
        #: The maximised log posterior (log marginal likelihood plus the hyperpriors) of the
        #: normalised data: what compares fits of the same data with different prior means.
        self.log_posterior_value_ = -self._neg_log_posterior(best_theta, X, y_norm)[0]
        p = self.kernel.theta.size
        self.kernel_ = self.kernel.with_theta(best_theta[:p])
        # The prior mean as fitted, a m(x) + b in the units of y, the normalisation's offset
        # included (without a learned scale: a = 1 and b = that offset).
        self.mean_scale_, self.mean_offset_ = 1.0, offset
        if self._n_mean:
            a, b = float(np.exp(best_theta[p])), float(best_theta[p + 1])
            m_offset, m_scale = self._m_standardisation
            # y = offset + scale (a (m - m_offset) / m_scale + b + GP) in the units of y.
            self.mean_scale_ = a * scale / m_scale
            self.mean_offset_ = offset + scale * b - self.mean_scale_ * m_offset
            y_norm = y_norm - a * self._m_train - b
        self.noise_variance_ = float(np.exp(best_theta[-1]))
        self.X_train_ = X
        self.y_train_ = y
        self.y_offset_ = offset
        self.y_scale_ = scale
        self._y_normalised = y_norm
        K = self.kernel_(X, X) + (self.noise_variance_ + _JITTER) * np.eye(len(X))
        try:
            self.L_ = cholesky(K, lower=True)
        except np.linalg.LinAlgError as exc:
            raise OptimizerError("the covariance matrix is not positive definite") from exc
        self.alpha_ = cho_solve((self.L_, True), y_norm)
        self.log_marginal_likelihood_value_ = -self._neg_lml(best_theta, X, self._y_normalised)[0]
        return self

    def _scales_for_learned_mean(
        self, y: FloatArray, m_train: FloatArray
    ) -> tuple[float, float, float]:
        """``(offset, scale)`` of y and the scale of m when a m + b is learned.

        Both are measured from zero (root mean square), not from their means, so that b = 0
        is a model that is off by a factor only: y's over the observations, m's over the
        domain (``mean_reference``) or else over the training inputs.
        """
        if self.mean_reference is not None:
            m_scale = float(np.hypot(*self.mean_reference))
        else:
            m_scale = float(np.sqrt(np.mean(m_train**2)))
        m_scale = m_scale if m_scale > 0 else 1.0
        scale = float(np.sqrt(np.mean(y**2))) if self.normalize_y else 1.0
        return 0.0, scale if scale > 0 else m_scale, m_scale

    @overload
    def predict(
        self, X: FloatArray, return_std: Literal[True] = ...
    ) -> tuple[FloatArray, FloatArray]: ...

    @overload
    def predict(self, X: FloatArray, return_std: Literal[False]) -> tuple[FloatArray, None]: ...

    def predict(
        self, X: FloatArray, return_std: bool = True
    ) -> tuple[FloatArray, FloatArray | None]:
        """Posterior mean and standard deviation of the latent function at ``X``.

        Args:
            X: (m, d) inputs.
            return_std: compute the standard deviation (else the second value is ``None``).

        Returns:
            ``(mean (m,), std (m,) or None)`` in the units of y; before ``fit`` the prior.
        """
        X = _as_inputs(X)
        prior = self._prior_mean(X)
        if not hasattr(self, "L_"):
            std = np.sqrt(self.kernel.diag(X)) if return_std else None
            return prior, std
        K_star = self.kernel_(X, self.X_train_)  # (m, n)
        # line 4: f* = k*^T alpha (plus the prior mean and the normalisation, Eq. 9)
        mean = self.mean_scale_ * prior + self.mean_offset_ + self.y_scale_ * (K_star @ self.alpha_)
        if not return_std:
            return mean, None
        v = solve_triangular(self.L_, K_star.T, lower=True)  # line 5: v = L \ k*
        var = self.kernel_.diag(X) - np.einsum("ij,ij->j", v, v)  # line 6: V[f*] = k** - v^T v
        return mean, self.y_scale_ * np.sqrt(np.maximum(var, 0.0))
