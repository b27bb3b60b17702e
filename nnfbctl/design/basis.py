"""Polynomial basis functions of the NN value functions ``V(x) = W^T sigma(x)`` of 001's
policy-iteration designs: monomials ``sigma_j(x) = prod_i x_i^{a_ji}`` given by their exponent
vectors ``a_j``, with the gradient in closed form (``d sigma_j / d x_i = a_ji x^{a_j - e_i}``).
Written in a design's ``design.json`` as the exponent list, so the designed controller
rebuilds the same basis.
"""

import itertools

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import ConfigError, show
from nnfbctl.kernel.pytree import component, static


def monomials(n_states, degrees):
    """The exponent vectors of all monomials in ``n_states`` variables of the total degrees
    ``degrees``, degree by degree, and in each degree by descending power of ``x_1`` (001's
    order: ``x1^2, x1 x2, x2^2, x1^4, x1^3 x2, ...``)."""
    exponents = []
    for degree in degrees:
        for a in itertools.product(range(degree, -1, -1), repeat=n_states):
            if sum(a) == degree:
                exponents.append(a)
    return tuple(exponents)


def even_polynomials(n_states, order):
    """The even polynomial basis up to ``order`` (001: 15 terms for two states and order 6)."""
    if isinstance(order, bool) or not isinstance(order, int) or order < 2 or order % 2:
        raise ConfigError("order", f"must be an even integer >= 2, got {show(order)}")
    return monomials(n_states, range(2, order + 1, 2))


@component
class PolynomialBasis:
    exponents: tuple = static()

    @property
    def size(self):
        return len(self.exponents)

    def _exponents(self):
        return np.array(self.exponents, dtype=int)

    def _power_table(self, x):
        """``x_i^p`` for ``p = 0 ... max exponent``, ``(n, p_max + 1)``: the monomials are
        gathered from it (integer powers by products, not ``exp(p log x)``, so ``x^0 = 1`` and
        every derivative is finite at ``x = 0``)."""
        top = int(self._exponents().max())
        n = x.shape[0]
        return jnp.cumprod(jnp.concatenate(
            [jnp.ones((n, 1)), jnp.broadcast_to(x[:, None], (n, top))], axis=1), axis=1)

    def __call__(self, x):
        """``sigma(x)``, shape ``(N,)``."""
        a = self._exponents()
        return jnp.prod(self._power_table(x)[np.arange(a.shape[1]), a], axis=1)

    def jacobian(self, x):
        """``d sigma / d x``, shape ``(N, n)``."""
        a = self._exponents()
        n = a.shape[1]
        lowered = np.maximum(a[:, None, :] - np.eye(n, dtype=int)[None, :, :], 0)  # a_j - e_i
        return a * jnp.prod(self._power_table(x)[np.arange(n), lowered], axis=2)

    def to_json(self):
        return [list(a) for a in self.exponents]

    @classmethod
    def from_json(cls, exponents):
        return cls(tuple(tuple(int(p) for p in a) for a in exponents))


def quadratic_part(basis, weights):
    """The symmetric ``P`` of the quadratic terms of ``w^T sigma(x)`` (``x^T P x``)."""
    n = len(basis.exponents[0])
    P = np.zeros((n, n))
    for a, w in zip(basis.exponents, np.asarray(weights), strict=True):
        if sum(a) == 2:
            i, j = (k for k in range(n) for _ in range(a[k]))
            P[i, j] += w / (1 if i == j else 2)
            P[j, i] = P[i, j]
    return P


def quadratic_weights(basis, P):
    """The weights that make ``w^T sigma(x) = x^T P x`` (``basis`` holds every quadratic
    monomial; the others get zero)."""
    P = np.asarray(P)
    weights = np.zeros(basis.size)
    for index, a in enumerate(basis.exponents):
        if sum(a) == 2:
            i, j = (k for k in range(len(a)) for _ in range(a[k]))
            weights[index] = P[i, j] * (1 if i == j else 2)
    if not np.allclose(quadratic_part(basis, weights), (P + P.T) / 2):
        raise ValueError("the basis lacks quadratic monomials")
    return weights
