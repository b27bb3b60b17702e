"""Pieces shared by the one-layer (functional-link) NN laws of 002: a fixed sigmoid basis, the
one-layer tuning law and small matrix checks.

A one-layer NN ``W^T phi(x)`` with a fixed basis is what 002 uses in its HJB-optimal controller
("a one-layer FLNN is used here", after eq. 56) and in the NN observer (eqs. 37-41, "both
sigma_0 and sigma_c must be selected as bases"). The basis here is the sigmoid hidden layer of
Table 1 (:func:`nnfbctl.networks.sigmoid.sigmoid_layer`) with its input weights drawn once from a
seed and never tuned (a random-feature functional link), so that it spans a spread of features
of the NN input as Table 1's ``V(0)`` does.
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import ConfigError, numeric_array, show
from nnfbctl.networks.sigmoid import sigmoid_layer


def basis(V, x):
    """``phi(x) = [1, sigma(V^T x)]``, the fixed basis with its bias unit."""
    return sigmoid_layer(V, x)[0]


def safe_norm(x):
    """``||x||`` with a zero (not NaN) gradient at ``x = 0``, where an error signal starts
    (an observer's output error at ``t = 0``), so that ``nnfb tune`` can differentiate."""
    squares = x @ x
    positive = squares > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, squares, 1.0)), 0.0)


def one_layer_rate(F, kappa, phi, r, W):
    """``W' = F phi r^T - kappa F ||r|| W``: the output-layer law of 002 Table 1 without the
    hidden-layer (backprop) term, as for a one-layer NN with a fixed basis."""
    return F * (jnp.outer(phi, r) - kappa * safe_norm(r) * W)


def square_matrix(key, value, n):
    """An ``n x n`` matrix: a scalar means ``value I``, a list of ``n`` a diagonal matrix, a
    list of ``n`` lists the matrix itself (no symmetry required)."""
    shapes = f"a scalar, a list of {n} or a {n}x{n} matrix"
    arr = numeric_array(key, value, allowed=shapes)
    if arr.ndim == 0:
        return np.diag(np.full(n, float(arr)))
    if arr.shape == (n,):
        return np.diag(arr)
    if arr.shape != (n, n):
        raise ConfigError(key, f"must be {shapes}, got {show(value)}")
    return arr


def smallest_eigenvalue(A):
    """The smallest eigenvalue of the symmetric part of ``A``."""
    return float(np.linalg.eigvalsh((A + A.T) / 2).min())
