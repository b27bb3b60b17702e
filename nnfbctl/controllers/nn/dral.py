"""Direct reinforcement adaptive learning (DRAL, 002 eqs. 42-43, Fig. 15; CATALOG 3.4
``dral``).

The PD critic loop and the robustifying term of 002 Table 1 with a one-layer net
``W^T sigma(x)`` whose hidden layer ``sigma(x) = sigma(V0^T x)`` is fixed (random, seeded; 002
eq. 43 writes ``sigma(x)``, a basis), with ``x`` the NN input of :mod:`nnfbctl.networks.inputs`::

    tau = W^T sigma(x) + Kv r - v,      v = -Kz (||W|| + Zm) r

The net sees only the reinforcement ``R = sgn(r)`` (values 0, +-1; 002 Fig. 14 and its text
define it as the signum, so the true sign is used, not a smooth one)::

    W' = F sigma(x) R^T - kappa F W

and logs ``lyapunov_r = sum_i |r_i|``, the part of the Lyapunov function of eq. 42 without the
unknown ideal weights. ``W(0) = 0`` (002: "the NN weights are initialized at zero").
:mod:`nnfbctl.controllers.nn.critic_nn` adds a critic net to this loop.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import FilteredErrorController, filtered_errors
from nnfbctl.controllers.nn.lewis_nn import (
    OneLayerGains,
    check_robust_gains,
    initial_hidden_weights,
)
from nnfbctl.kernel.errors import require_positive
from nnfbctl.kernel.linalg import mv, tmv
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory
from nnfbctl.networks.inputs import NNInput
from nnfbctl.networks.sigmoid import sigmoid_layer
from nnfbctl.networks.tuning import robustifying_term


@component
class DRAL(FilteredErrorController):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    net: OneLayerGains
    V0: jnp.ndarray
    nn_input: NNInput = static(NNInput())

    @factory("controller")
    @classmethod
    def create(cls, Kv, Lam, hidden: int = 10, F: float = 50.0, kappa: float = 0.1,
               Kz: float = 0.1, Zm: float = 20.0, V_init_scale: float = 1.0, seed: int = 0,
               input: str = "plain", plant=None):
        for key, value in (("F", F), ("kappa", kappa)):
            require_positive(key, value)
        check_robust_gains(Kz, Zm)
        nn_input = NNInput.create(input, plant)
        V0 = initial_hidden_weights(nn_input.size(Kv.shape[0]), hidden, V_init_scale, seed)
        return cls(Kv, Lam, OneLayerGains.create(F, kappa, Kz, Zm), V0, nn_input)

    def initial_state(self):
        return {"W": jnp.zeros((self.V0.shape[1] + 1, self.Kv.shape[0]))}

    def control(self, t, meas, ref, z):
        W = z["W"]
        err = filtered_errors(meas, ref, self.Lam)
        r = err.r
        sigma = sigmoid_layer(self.V0, self.nn_input(meas, ref, err))[0]
        R = jnp.sign(r)
        f_hat = tmv(W, sigma)
        W_norm = jnp.linalg.norm(W)
        tau = f_hat + mv(self.Kv, r) - robustifying_term(self.net.Kz, self.net.Zm, (W_norm,), r)
        W_dot = self.net.F * (jnp.outer(sigma, R) - self.net.kappa * W)
        signals = {"W_norm": W_norm, "nn_output": f_hat, "reinforcement": R,
                   "lyapunov_r": jnp.sum(jnp.abs(r))}
        return tau, {"W": W_dot}, signals
