"""PD (and PID) tracking control on the filtered error (000, 001; CATALOG 3.1).

``tau = Kv r + Ki int_0^t e dt``, ``r = edot + Lam e``: the industry-standard baseline the NN and
adaptive controllers are compared against. The integral of ``e`` is the controller's state when
``Ki`` is given.
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.controllers.base import NO_STATE, FilteredErrorController, tracking_errors
from nnfbctl.kernel.errors import gain_matrix
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component, leaf, static
from nnfbctl.kernel.registry import factory


@component
class PD(FilteredErrorController):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    Ki: jnp.ndarray
    has_integral: bool = static(False)

    @factory("controller")
    @classmethod
    def create(cls, Kv, Lam, Ki=None):
        """``Ki``: none (PD), or a scalar, per-joint list or matrix, positive definite."""
        n = Kv.shape[0]
        if Ki is None:
            return cls(Kv, Lam, leaf(np.zeros((n, n))), False)
        return cls(Kv, Lam, leaf(gain_matrix("Ki", Ki, n)), True)

    def initial_state(self):
        return jnp.zeros(self.Kv.shape[0]) if self.has_integral else NO_STATE

    def control(self, t, meas, ref, z):
        e, _, r = tracking_errors(meas, ref, self.Lam)
        if self.has_integral:
            return mv(self.Kv, r) + mv(self.Ki, z), e, {}
        return mv(self.Kv, r), NO_STATE, {}
