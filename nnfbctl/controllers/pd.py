"""PD (and PID) tracking control on the filtered error (000, 001; CATALOG 3.1).

``tau = Kv r + Ki int_0^t e dt``, ``r = edot + Lam e``: the industry-standard baseline the NN and
adaptive controllers are compared against. The integral of ``e`` is the controller's state when
``Ki`` is given.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import NO_STATE, tracking_errors
from nnfbctl.linalg import mv
from nnfbctl.pytree import component, static


@component
class PD:
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    Ki: jnp.ndarray
    has_integral: bool = static(False)

    @classmethod
    def create(cls, Kv, Lam, Ki=None):
        n = Kv.shape[0]
        has_integral = Ki is not None
        return cls(Kv, Lam, Ki if has_integral else jnp.zeros((n, n)), has_integral)

    def initial_state(self):
        return jnp.zeros(self.Kv.shape[0]) if self.has_integral else NO_STATE

    def control(self, t, meas, ref, z):
        e, _, r = tracking_errors(meas, ref, self.Lam)
        if self.has_integral:
            return mv(self.Kv, r) + mv(self.Ki, z), e, {}
        return mv(self.Kv, r), NO_STATE, {}
