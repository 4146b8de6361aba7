"""Kernels: analytic gradients against the generic finite differences, product rule."""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning.kernels import Kernel, Product, SquaredExponential


def _numeric_gradient(kernel: Kernel, X: np.ndarray) -> np.ndarray:
    return Kernel.gradient(kernel, X)


def test_se_gradient_matches_finite_differences() -> None:
    X = np.random.default_rng(0).uniform(0, 1, (7, 3))
    k = SquaredExponential([0.2, 0.5, 1.5], 2.0, periods=[1.0, None, 1.0])
    np.testing.assert_allclose(k.gradient(X), _numeric_gradient(k, X), rtol=1e-6, atol=1e-9)


def test_product_gradient_and_values() -> None:
    X = np.random.default_rng(1).uniform(0, 1, (6, 3))
    a = SquaredExponential([0.3, 0.4], 1.5, dims=[0, 1])
    b = SquaredExponential([2.0], 0.5, dims=[2])
    p = Product(a, b)
    np.testing.assert_allclose(p(X, X), a(X, X) * b(X, X))
    np.testing.assert_allclose(p.gradient(X), _numeric_gradient(p, X), rtol=1e-6, atol=1e-9)
    assert p.with_theta(p.theta + 0.1).theta == pytest.approx(p.theta + 0.1)


def test_bad_kernel_arguments_raise() -> None:
    with pytest.raises(OptimizerError, match="length_scales"):
        SquaredExponential([0.0])
    with pytest.raises(OptimizerError, match="periods"):
        SquaredExponential([1.0, 1.0], periods=[360.0])
