"""``actuator=saturation``: each input limited to ``[-u_max, u_max]`` (the torque limit of a
real drive), ``u = clip(v, -u_max, u_max)``."""

import jax.numpy as jnp

from nnfbctl.kernel.errors import require_positive
from nnfbctl.kernel.protocols import Actuator
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import joint_vector


@component
class Saturation(Actuator):
    u_max: jnp.ndarray

    @factory("actuator")
    @classmethod
    def create(cls, u_max=50.0, n_inputs=1):
        """``u_max``: a number for every input, or one per input."""
        u_max = joint_vector(u_max, n_inputs, "u_max")
        require_positive("u_max", u_max)
        return cls(u_max)

    def apply(self, t, v, s):
        return jnp.clip(v, -self.u_max, self.u_max), s
