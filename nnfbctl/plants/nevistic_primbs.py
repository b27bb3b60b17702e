"""The nonlinear plant with a known optimal value function of Nevistic and Primbs (1996),
constructed by their converse-HJB approach, as the nonlinear example of Vrabie and Lewis
(2009)::

    x1' = -x1 + x2
    x2' = -x1/2 - x2/2 (1 - (cos(2 x1) + 2)^2) + (cos(2 x1) + 2) u

For the cost ``int (x^T x + u^2) dt`` (``Q = I``, ``R = 1``) the optimal value is
``V*(x) = x1^2/2 + x2^2`` and the optimal control ``u* = -(cos(2 x1) + 2) x2`` (the HJB
``grad V*^T f + x^T x - (g^T grad V*)^2 / 4 = 0`` holds identically). ``V*`` is logged beside
``x`` as ``optimal_value``. An input-affine plant (``drift`` ``f``, ``input_gain`` ``g``) for
``nnfb design method=ghjb``, whose basis ``x1^2, x1 x2, x2^2`` holds ``V*`` exactly.
"""

import jax.numpy as jnp

from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.input_affine import InputAffinePlant
from nnfbctl.plants.state_space import state_vector
from nnfbctl.plants.world import World


def input_coefficient(x1):
    """``cos(2 x1) + 2``."""
    return jnp.cos(2 * x1) + 2


@component
class NevisticPrimbs(InputAffinePlant):
    x0: jnp.ndarray
    world: World

    @factory("plant")
    @classmethod
    def create(cls, x0=(1.0, -1.0)):
        return cls(state_vector("x0", x0, 2), World.ideal(1))

    def drift(self, x):
        x1, x2 = x[0], x[1]
        c = input_coefficient(x1)
        return jnp.stack([-x1 + x2, -x1 / 2 - x2 / 2 * (1 - c**2)])

    def input_gain(self, x):
        return jnp.stack([jnp.zeros(()), input_coefficient(x[0])])[:, None]

    def optimal_value(self, x):
        """``V*(x) = x1^2/2 + x2^2``."""
        return x[0] ** 2 / 2 + x[1] ** 2

    def invariants(self, x):
        return {"optimal_value": self.optimal_value(x)}
