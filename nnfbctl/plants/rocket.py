"""Rocket orbit injection (001 "Optimality in Control Systems Design: Rocket Orbit Injection";
CATALOG 1.11): a rocket of constant thrust ``F`` in a plane about an attracting centre of
gravitational parameter ``mu``, steered by the thrust angle ``phi`` (the input, rad; measured
from the local horizontal, positive outward)::

    r' = w                                          (r: radius, w: radial velocity)
    w' = v^2 / r - mu / r^2 + (F / m) sin(phi)      (v: tangential velocity)
    v' = -w v / r + (F / m) cos(phi)
    m' = -mdot                                      (m: mass, constant propellant flow)

The first three equations are 001's. Its mass equation reads ``m' = -F m``, which is garbled
(dimensionally wrong, and it would make the propellant flow proportional to the mass); this
module follows the primary publication, Bryson and Ho, *Applied Optimal Control* (1975),
pp. 66-69, the maximum-radius orbit transfer (after Moyer and Pinkham 1964): thrust ``F`` and
flow ``mdot`` constant, so ``m(t) = m0 - mdot t``. The defaults are its normalized numbers:
``mu = 1``, ``r0 = 1``, ``w0 = 0``, a circular start ``v0 = sqrt(mu / r0) = 1``, ``m0 = 1``,
``F = 0.1405``, ``mdot = 0.0749`` (an Earth-to-Mars transfer of 193 days takes ``t = 3.32``).
``v0: null`` starts on the circular orbit at ``r0``.

The propellant runs out at ``t = m0 / mdot`` (13.35 with the defaults); the model holds only
before, so a run whose ``sim.t_final`` reaches it is refused.

The state ``(r, w, v, m)`` is measured whole (outputs ``r``, ``w``, ``v``, ``m``); nothing is
tracked. ``controller=none`` holds a constant angle (``controller.input``: 0 thrusts
tangentially); ``nnfb design method=orbit_transfer plant=rocket`` computes the optimal
program, which ``controller=designed`` plays back. Logged beside the outputs: the specific
orbital ``energy`` ``(w^2 + v^2) / 2 - mu / r`` and ``angular_momentum`` ``r v`` (both
constant without thrust) and ``circular_speed_error`` ``v - sqrt(mu / r)`` (0, with ``w = 0``,
on a circular orbit).
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import (
    ConfigError,
    require_nonnegative,
    require_number,
    require_positive,
    show,
)
from nnfbctl.kernel.pytree import component, leaf
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.state_space import StateSpacePlant
from nnfbctl.plants.world import World


@component
class Rocket(StateSpacePlant):
    mu: jnp.ndarray
    F: jnp.ndarray
    mdot: jnp.ndarray
    x0: jnp.ndarray  # (r0, w0, v0, m0)
    world: World

    outputs = ("r", "w", "v", "m")
    input_name = "phi"

    @factory("plant")
    @classmethod
    def create(cls, mu: float = 1.0, F: float = 0.1405, mdot: float = 0.0749, r0: float = 1.0,
               w0: float = 0.0, v0: float | None = None, m0: float = 1.0):
        """``v0``: the initial tangential velocity (null: circular, ``sqrt(mu / r0)``)."""
        for key, value in (("mu", mu), ("r0", r0), ("m0", m0)):
            require_positive(key, value)
        require_nonnegative("F", F)
        require_nonnegative("mdot", mdot)
        require_number("w0", w0)
        if v0 is not None:
            require_number("v0", v0, "a number or null (circular)")
        v_start = (mu / r0) ** 0.5 if v0 is None else v0
        return cls(*(leaf(v) for v in (mu, F, mdot)), leaf([r0, w0, v_start, m0]),
                   World.ideal(1))

    @property
    def n_inputs(self):
        return 1

    @property
    def state_names(self):
        return self.outputs

    def burnout_time(self):
        """When the propellant runs out (``m0 / mdot``; infinite without flow)."""
        m0, mdot = float(np.asarray(self.x0)[3]), float(np.asarray(self.mdot))
        return m0 / mdot if mdot > 0 else float("inf")

    def check_horizon(self, t_final, key="sim.t_final"):
        """Refuse a horizon at or past burnout (``key``: the setting that gave it)."""
        if t_final >= self.burnout_time():
            raise ConfigError(key, f"must be below m0 / mdot = "
                              f"{self.burnout_time():.4g}, when the rocket's mass m0 - mdot t "
                              f"reaches 0, got {show(t_final)}")

    def output_parts(self, x):
        return {name: x[i:i + 1] for i, name in enumerate(self.outputs)}

    def rate(self, t, x, u):
        r, w, v, m = x[0], x[1], x[2], x[3]
        phi = u[0]
        thrust = self.F / m
        return jnp.stack([w,
                          v**2 / r - self.mu / r**2 + thrust * jnp.sin(phi),
                          -w * v / r + thrust * jnp.cos(phi),
                          -self.mdot])

    def invariants(self, x):
        r, w, v = x[0], x[1], x[2]
        return {"energy": (w**2 + v**2) / 2 - self.mu / r, "angular_momentum": r * v,
                "circular_speed_error": v - jnp.sqrt(self.mu / r)}
