"""Feedback linearization with known ``f`` (000, "Feedback Linearization Controller").

``u = v + yd'' + Lam e'`` with ``v = f(x) + Kv r`` gives ``r' = -Kv r``. For a mechanical plant
the known function is ``f = M zeta1 + Vm zeta2 + G + F`` (002 eq. 21), so
``tau = f(x) + Kv r`` makes ``M r' = -(Vm + Kv) r``; with unit inertia (``linear2``,
``lagrange1``) this is 000's law term for term.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import NO_STATE, FilteredErrorController, filtered_errors
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory


@component
class FeedbackLinearization(FilteredErrorController):
    model: object
    Kv: jnp.ndarray
    Lam: jnp.ndarray

    requires = frozenset({"rigid_body_model"})

    @factory("controller")
    @classmethod
    def create(cls, plant, Kv, Lam):
        return cls(plant.model, Kv, Lam)

    def initial_state(self):
        return NO_STATE

    def control(self, t, meas, ref, z):
        err = filtered_errors(meas, ref, self.Lam)
        f = self.model.lewis_f(meas.q, meas.qdot, err.zeta1, err.zeta2)
        return f + mv(self.Kv, err.r), NO_STATE, {}
