"""``actuator=backlash``: gear backlash, a dynamic nonlinearity with its own state (CATALOG 1.8;
000 "Backlash - a dynamic nonlinearity"; Tao & Kokotovic 1995, 1996; Selmic & Lewis 2000).

Tao and Kokotovic's model drives the output ``tau`` by the input's rate: ``tau' = m v'`` while
in contact on the upper side (``tau = m (v - d_+)``, ``v' > 0``) or on the lower side
(``tau = m (v - d_-)``, ``v' < 0``), and ``tau' = 0`` inside the gap of width ``d_+ - d_-``.
Equivalently ``tau`` always lies in the band ``[m (v - d_+), m (v - d_-)]`` and moves only when
an edge of the band pushes it.

The actuator's input ``v`` is a command with no derivative at hand (``Actuator.apply`` sees
``v``, not ``v'``), so the output is a state that relaxes onto the band with the contact's time
constant ``T_c``::

    tau' = (clip(tau, m (v - d_+), m (v - d_-)) - tau) / T_c

Inside the gap the rate is exactly 0 (no torque is transmitted, ``tau`` holds); in contact
``tau`` follows the pushing edge with a first-order lag ``T_c`` (a stiff gear mesh), i.e.
``tau' -> m v'`` as ``T_c -> 0``, which is Tao and Kokotovic's model (the Yosida
regularization of the play operator). The output is the state, so it can be measured (the
backlash output torque that Selmic and Lewis's compensator feeds back). RK4 needs
``sim.dt < 2.7 T_c`` to integrate the relaxation stably; the default ``T_c = 5 ms`` is 5 steps
of the default ``sim.dt``.
"""

import jax.numpy as jnp

from nnfbctl.actuators.stateful import StatefulActuator
from nnfbctl.kernel.errors import ConfigError, require_positive, show
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import joint_vector


@component
class Backlash(StatefulActuator):
    d_plus: jnp.ndarray
    d_minus: jnp.ndarray
    m: jnp.ndarray
    contact_time_constant: jnp.ndarray

    @factory("actuator")
    @classmethod
    def create(cls, d_plus=5.0, d_minus=-5.0, m=1.0, contact_time_constant: float = 0.005,
               n_inputs=1):
        """``d_plus``, ``d_minus``, ``m``: a number for every input, or one per input; the gap
        ``d_plus - d_minus`` >= 0, ``m`` > 0, ``contact_time_constant`` > 0 (seconds)."""
        d_plus, d_minus, m = (joint_vector(value, n_inputs, key) for key, value in
                              (("d_plus", d_plus), ("d_minus", d_minus), ("m", m)))
        if not bool(jnp.all(d_plus >= d_minus)):
            raise ConfigError("d_minus", f"must not exceed d_plus (the gap d_plus - d_minus "
                              f"must be >= 0), got d_minus = {show(d_minus)}, "
                              f"d_plus = {show(d_plus)}")
        require_positive("m", m)
        require_positive("contact_time_constant", contact_time_constant)
        return cls(d_plus, d_minus, m, jnp.asarray(contact_time_constant, float))

    def initial_state(self, n_inputs):
        return jnp.zeros(n_inputs)

    def output(self, s):
        return s

    def apply(self, t, v, s):
        pushed = jnp.clip(s, self.m * (v - self.d_plus), self.m * (v - self.d_minus))
        return s, (pushed - s) / self.contact_time_constant
