"""Fixed bases of a functional-link NN ``W^T phi(x)`` on an evenly spaced grid (002 eq. 11).

Both are separable: one set of 1-D activations per input component, the basis the tensor
product over components (``centers^d`` functions for ``d`` inputs), as the 2-D examples of
002 Figs. 2-3.

* ``rbf``: Gaussians ``exp(-(x_k - c)^2 / 2v)`` (002 eqs. 12-14, diagonal covariance ``v I``);
* ``cmac``: first-order splines (triangles of half-width one grid spacing, 002 Fig. 3), which
  sum to one on the grid: at any ``x`` only ``2^d`` of them are nonzero.
"""

import jax.numpy as jnp
import numpy as np

BASES = ("rbf", "cmac")


def grid_centers(low, high, centers):
    """``(d, centers)`` evenly spaced centers for the per-component ranges ``[low, high]``."""
    return np.linspace(low, high, centers, axis=-1)


def tensor_product(activations):
    """The ``prod_k a_k[i_k]`` over every index tuple, as one vector (the first component's
    index varies slowest)."""
    phi = activations[0]
    for a in activations[1:]:
        phi = (phi[:, None] * a[None, :]).reshape(-1)
    return phi


def activations(kind, x, centers, width):
    """Per-component 1-D activations ``(d, centers)`` at ``x``: Gaussians of variance ``width``
    (``rbf``) or triangles of half-width ``width`` (``cmac``)."""
    distance = x[:, None] - centers
    if kind == "rbf":
        return jnp.exp(-0.5 * distance**2 / width)
    return jnp.maximum(0.0, 1.0 - jnp.abs(distance) / width)


def basis(kind, x, centers, width):
    """``phi(x)`` (length ``centers.shape[1] ** d``)."""
    a = activations(kind, x, centers, width)
    return tensor_product([a[k] for k in range(a.shape[0])])
