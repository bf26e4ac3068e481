"""Chebyshev-Gauss-Lobatto collocation on [-1, 1] (Trefethen, Spectral Methods in MATLAB,
programs cheb.m and clencurt.m)."""

from __future__ import annotations

import numpy as np


def nodes(n: int) -> np.ndarray:
    """x_j = cos(pi j / n), j = 0..n, shape [n + 1] (from +1 down to -1)."""
    return np.cos(np.pi * np.arange(n + 1) / n)


def differentiation_matrix(n: int) -> np.ndarray:
    """D, shape [n + 1, n + 1]: (D u)_i = u'(x_i) for the interpolant of u on nodes(n)."""
    x = nodes(n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dx = x[:, None] - x[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    # Diagonal from the rows summing to zero (derivative of a constant), the stable form.
    return d - np.diag(d.sum(axis=1))


def clenshaw_curtis_weights(n: int) -> np.ndarray:
    """w, shape [n + 1]: sum_j w_j u(x_j) = integral over [-1, 1] of the interpolant of u."""
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    inner = slice(1, n)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n * n - 1)
        for m in range(1, n // 2):
            v -= 2.0 * np.cos(2 * m * theta[inner]) / (4 * m * m - 1)
        v -= np.cos(n * theta[inner]) / (n * n - 1)
    else:
        w[0] = w[n] = 1.0 / (n * n)
        for m in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * m * theta[inner]) / (4 * m * m - 1)
    w[inner] = 2.0 * v / n
    return w
