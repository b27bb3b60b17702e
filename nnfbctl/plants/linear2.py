"""Linear second-order SISO plant ``yddot + a1 ydot + a2 y = u`` (CATALOG 1.3; 000 Example 1).

Written in the mechanical form with unit inertia: ``M = 1``, ``Vm = 0``, ``F = a1 ydot``,
``G = a2 y``. The unknown function of 000 is ``f(x) = a1 ydot + a2 y = W^T phi(x)`` with
``phi = [ydot, y]``, ``W = [a1, a2]`` (the seed prints ``[y, ydot]``; the product it writes,
``a1 ydot + a2 y``, fixes the order), so the regressor is ``Y = phi^T`` and the known part is
the unit-inertia term ``zeta1``.
"""

import jax.numpy as jnp

from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import MechanicalPlant, UnitInertiaModel

PARAMETERS = ("a1", "a2")


@component
class Linear2Model(UnitInertiaModel):
    a1: jnp.ndarray
    a2: jnp.ndarray
    n_joints: int = static(1)

    PARAMETERS = PARAMETERS

    def G(self, q):
        return self.a2 * q

    def F(self, qdot):
        return self.a1 * qdot

    def regressor(self, q, qdot, zeta1, zeta2, friction=False):
        return jnp.stack([qdot, q], axis=1)


class Linear2:
    """``plant=linear2``."""

    @factory("plant")
    @staticmethod
    def create(a1: float = 3.0, a2: float = 5.0, y0: float = 0.0, ydot0: float = 0.0):
        model = Linear2Model(jnp.asarray(a1, float), jnp.asarray(a2, float))
        return MechanicalPlant.create(model, y0, ydot0)
