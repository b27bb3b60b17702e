"""One-DOF nonlinear Lagrange plant ``yddot + d(y, ydot) + k(y) = u`` (CATALOG 1.4; 000
Example 2) with

    d(y, ydot) = c1 ydot + c2 ydot |ydot| + Fc tanh(ydot / eps_friction)   (damping, friction)
    k(y)       = k1 y + k3 y^3                                             (stiffness)

Linear in the parameters ``theta = [c1, c2, Fc, k1, k3]`` with the regressor
``[ydot, ydot |ydot|, tanh(ydot / eps_friction), y, y^3]`` (``eps_friction`` known).
"""

import jax.numpy as jnp

from nnfbctl.kernel.errors import require_positive
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import MechanicalPlant, UnitInertiaModel

PARAMETERS = ("c1", "c2", "Fc", "k1", "k3")


@component
class Lagrange1Model(UnitInertiaModel):
    c1: jnp.ndarray
    c2: jnp.ndarray
    Fc: jnp.ndarray
    k1: jnp.ndarray
    k3: jnp.ndarray
    eps_friction: jnp.ndarray
    n_joints: int = static(1)

    PARAMETERS = PARAMETERS

    def G(self, q):
        return self.k1 * q + self.k3 * q**3

    def F(self, qdot):
        return (self.c1 * qdot + self.c2 * qdot * jnp.abs(qdot)
                + self.Fc * jnp.tanh(qdot / self.eps_friction))

    def regressor(self, q, qdot, zeta1, zeta2, friction=False):
        columns = [qdot, qdot * jnp.abs(qdot), jnp.tanh(qdot / self.eps_friction), q, q**3]
        return jnp.stack(columns, axis=1)


class Lagrange1:
    """``plant=lagrange1``."""

    @factory("plant")
    @staticmethod
    def create(c1: float = 0.5, c2: float = 0.3, Fc: float = 0.8, k1: float = 2.0,
               k3: float = 1.0, eps_friction: float = 0.05, y0: float = 0.0, ydot0: float = 0.0):
        require_positive("eps_friction", eps_friction)
        values = (c1, c2, Fc, k1, k3, eps_friction)
        model = Lagrange1Model(*(jnp.asarray(v, float) for v in values))
        return MechanicalPlant.create(model, y0, ydot0)
