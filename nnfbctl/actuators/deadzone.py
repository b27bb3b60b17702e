"""``actuator=deadzone``: the nonsymmetric deadzone of CATALOG 1.8 (002 Fig. 10; Tao &
Kokotovic 1994; Selmic & Lewis 2000), on each input::

    D(v) = m_r (v - d_r)   for v >= d_r
           0               for d_l < v < d_r
           m_l (v - d_l)   for v <= d_l

written as ``m_r max(v - d_r, 0) + m_l min(v - d_l, 0)`` (the same map, since ``d_l < d_r``).
A static map: no state of its own.
"""

import jax.numpy as jnp

from nnfbctl.kernel.errors import ConfigError, require_positive, show
from nnfbctl.kernel.protocols import Actuator
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import joint_vector


@component
class Deadzone(Actuator):
    d_r: jnp.ndarray
    d_l: jnp.ndarray
    m_r: jnp.ndarray
    m_l: jnp.ndarray

    @factory("actuator")
    @classmethod
    def create(cls, d_r=10.0, d_l=-7.5, m_r=1.0, m_l=1.0, n_inputs=1):
        """Each value: a number for every input, or one per input; ``d_l < d_r``, slopes > 0."""
        d_r, d_l, m_r, m_l = (joint_vector(value, n_inputs, key) for key, value in
                              (("d_r", d_r), ("d_l", d_l), ("m_r", m_r), ("m_l", m_l)))
        if not bool(jnp.all(d_l < d_r)):
            raise ConfigError("d_l", f"must be below d_r (the deadzone is d_l < v < d_r), got "
                              f"d_l = {show(d_l)}, d_r = {show(d_r)}")
        require_positive("m_r", m_r)
        require_positive("m_l", m_l)
        return cls(d_r, d_l, m_r, m_l)

    def apply(self, t, v, s):
        return self.m_r * jnp.maximum(v - self.d_r, 0.0) + self.m_l * jnp.minimum(v - self.d_l,
                                                                                  0.0), s
