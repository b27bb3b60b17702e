"""Adaptive plus robust control (000 "Adaptive plus robust control"; CATALOG 3.3).

The adaptive law of :mod:`adaptive_lip` for the part of ``f`` linear in known parameters, plus the
boundary-layer term of :mod:`robust` for a bounded remainder (unmodelled friction, disturbance):

    tau = known + Y theta_hat + Kv r - v_r,     theta_hat' = Gamma Y^T r
"""

import jax.numpy as jnp

from nnfbctl.controllers.adaptive.adaptive_lip import AdaptiveLIP
from nnfbctl.controllers.base import FilteredErrorController, filtered_errors
from nnfbctl.controllers.robust.robust import BoundingFunction, boundary_layer_term
from nnfbctl.kernel.errors import require_positive
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory


@component
class AdaptiveRobust(FilteredErrorController):
    adaptive: AdaptiveLIP
    bound: BoundingFunction
    eps: jnp.ndarray

    @factory("controller")
    @classmethod
    def create(cls, plant, Kv, Lam, Gamma=10.0, theta0=0.0, estimate_friction: bool = False,
               bound=(0.5, 0.0, 0.0), bound_zeta: float = 0.0, eps: float = 0.05):
        require_positive("eps", eps)
        adaptive = AdaptiveLIP.create(plant, Kv, Lam, Gamma, theta0, estimate_friction)
        return cls(adaptive, BoundingFunction.create(bound, bound_zeta), jnp.asarray(eps, float))

    @property
    def Lam(self):
        return self.adaptive.Lam

    def initial_state(self):
        return self.adaptive.initial_state()

    def control(self, t, meas, ref, z):
        tau, theta_dot, signals = self.adaptive.control(t, meas, ref, z)
        err = filtered_errors(meas, ref, self.Lam)
        F = self.bound(meas, err)
        return tau - boundary_layer_term(err.r, F, self.eps), theta_dot, {**signals, "bound_F": F}

    def diagnostics(self, plant, t, meas, ref, z):
        return self.adaptive.diagnostics(plant, t, meas, ref, z)
