"""Volterra's predator-prey model (001 "Volterra's fishes", "Effects of overcrowding"; CATALOG
1.11)::

    x1' = a x1 - b x1 x2 - e x1^2 + u1      (x1: prey; e: overcrowding, 0 in Volterra's model)
    x2' = -c x2 + d x1 x2 + u2              (x2: predator)

from ``x0 = (2, 2)`` (001's trajectory). ``u`` (stocking or harvesting rates) is zero with
``controller=none``. The seed gives no values of ``a, b, c, d``; the defaults are 1 (Volterra's
orbit about ``(c/d, a/b) = (1, 1)``), and ``e`` is 0.

Logged beside ``x``: ``lyapunov = d (x1 - x1* ln x1) + b (x2 - x2* ln x2)`` about the interior
equilibrium ``x* = (c/d, (a - e c/d)/b)``, and ``equilibrium_distance = |x - x*|``. Without
overcrowding ``x* = (c/d, a/b)`` and ``lyapunov`` is Volterra's first integral
``d x1 - c ln x1 + b x2 - a ln x2``, constant on the closed orbit; with ``e > 0`` its rate is
``-e d (x1 - x1*)^2 <= 0`` and the state tends to ``x*`` (the stable equilibrium point of 001).
``e`` must leave ``x*`` in the open quadrant (``a d > e c``).
"""

import jax.numpy as jnp

from nnfbctl.kernel.errors import ConfigError, require_nonnegative, require_positive, show
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.state_space import StateSpacePlant, state_vector
from nnfbctl.plants.world import World


@component
class Volterra(StateSpacePlant):
    a: jnp.ndarray
    b: jnp.ndarray
    c: jnp.ndarray
    d: jnp.ndarray
    e: jnp.ndarray
    x0: jnp.ndarray
    world: World

    @factory("plant")
    @classmethod
    def create(cls, a: float = 1.0, b: float = 1.0, c: float = 1.0, d: float = 1.0,
               e: float = 0.0, x0=(2.0, 2.0)):
        for key, value in (("a", a), ("b", b), ("c", c), ("d", d)):
            require_positive(key, value)
        require_nonnegative("e", e)
        if a * d <= e * c:
            raise ConfigError("e", f"must be below a d / c = {show(a * d / c)} (the "
                              f"equilibrium x2* = (a - e c/d)/b must be positive), got {show(e)}")
        start = state_vector("x0", x0, 2, allowed="a list of 2 positive numbers")
        require_positive("x0", start.tolist())
        return cls(*(jnp.asarray(v, float) for v in (a, b, c, d, e)), start, World.ideal(2))

    def equilibrium(self):
        x1 = self.c / self.d
        return jnp.stack([x1, (self.a - self.e * x1) / self.b])

    def rate(self, t, x, u):
        x1, x2 = x[0], x[1]
        return jnp.stack([self.a * x1 - self.b * x1 * x2 - self.e * x1**2,
                          -self.c * x2 + self.d * x1 * x2]) + u

    def invariants(self, x):
        star = self.equilibrium()
        weights = jnp.stack([self.d, self.b])
        lyapunov = jnp.sum(weights * (x - star * jnp.log(x)))
        return {"lyapunov": lyapunov, "equilibrium_distance": jnp.linalg.norm(x - star)}
