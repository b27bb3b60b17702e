"""One-layer functional-link NN controller with a fixed basis (002 eq. 11; RBF 002 eqs. 12-14,
CMAC 002 Fig. 3; CATALOG 3.4 ``flnn``).

    tau = W^T phi(s) + Kv r - v,      v = -Kz (||W|| + Zm) r
    W'  = F phi(s) r^T - kappa F ||r|| W

Only ``W`` is tuned (the first layer of an RBF or CMAC net is fixed, 002 text after eq. 14);
``W(0) = 0``. The basis (:mod:`nnfbctl.networks.basis`, ``controller.basis``) is a
tensor-product grid of ``centers`` points per component over ``[grid_min, grid_max]``: ``rbf``
Gaussians of variance ``variance`` (eq. 12, ``v``), ``cmac`` triangles one grid spacing wide.

The basis argument ``s`` is the arm's state ``[q, qdot]`` (``input=plain``) or, with
``input=preprocessed``, ``[cos q_r, sin q_r, q_p, qdot]`` (the joint part of 002 eq. 33): a grid
over the ten components of the two-layer nets' input would need ``centers^10`` functions.
On a periodic reference the state determines ``zeta1, zeta2`` along the orbit, so ``W^T phi``
can learn ``f`` there (002 uses the same one-layer net in its observer and HJB controllers).

Logged: ``W_norm``, ``nn_output``; diagnostic ``lyapunov_r = r^T M r / 2``.
"""

import math

import jax.numpy as jnp
import numpy as np

from nnfbctl.controllers.base import FilteredErrorController, filtered_errors
from nnfbctl.controllers.nn.lewis_nn import OneLayerGains, check_robust_gains
from nnfbctl.kernel.errors import ConfigError, per_entry, require_integer, require_positive, show
from nnfbctl.kernel.linalg import mv, tmv
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory
from nnfbctl.networks.basis import BASES, basis, grid_centers
from nnfbctl.networks.inputs import NNInput
from nnfbctl.networks.tuning import e_modification, robustifying_term, tracking_lyapunov

MAX_BASIS = 20000


def grid_bound(key, value, d):
    """A grid bound: one number for every basis component, or a list of ``d``."""
    return per_entry(key, value, d, f"a number or a list of {d} (one per basis input)")


@component
class FLNN(FilteredErrorController):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    net: OneLayerGains
    centers: jnp.ndarray  # (d, centers)
    width: jnp.ndarray    # (d, 1): variance (rbf) or grid spacing (cmac)
    basis: str = static("rbf")
    nn_input: NNInput = static(NNInput())

    @factory("controller")
    @classmethod
    def create(cls, Kv, Lam, basis: str = "rbf", centers: int = 5, grid_min=-1.5,
               grid_max=1.5, variance: float = 0.5, F: float = 50.0, kappa: float = 0.1,
               Kz: float = 0.1, Zm: float = 20.0, input: str = "plain", plant=None):
        if basis not in BASES:
            raise ConfigError("basis", f"must be one of {', '.join(BASES)}, got {basis!r}")
        for key, value in (("F", F), ("kappa", kappa), ("variance", variance)):
            require_positive(key, value)
        check_robust_gains(Kz, Zm)
        require_integer("centers", centers, 2)
        nn_input = NNInput.create(input, plant)
        n = Kv.shape[0]
        d = nn_input.joint_feature_count(n) + n
        size = centers**d
        if size > MAX_BASIS:
            raise ConfigError("centers", f"the basis would have {centers}^{d} = {size:.3g} "
                              f"functions ({d} basis inputs); at most {MAX_BASIS}")
        low, high = grid_bound("grid_min", grid_min, d), grid_bound("grid_max", grid_max, d)
        if not np.all(high > low):
            raise ConfigError("grid_max", f"must exceed grid_min in every component, got "
                              f"{show(grid_max)} against {show(grid_min)}")
        spacing = (high - low) / (centers - 1)
        width = np.full(d, float(variance)) if basis == "rbf" else spacing
        return cls(Kv, Lam, OneLayerGains.create(F, kappa, Kz, Zm),
                   jnp.asarray(grid_centers(low, high, centers)), jnp.asarray(width[:, None]),
                   basis, nn_input)

    @property
    def size(self):
        return math.prod([self.centers.shape[1]] * self.centers.shape[0])

    def initial_state(self):
        return {"W": jnp.zeros((self.size, self.Kv.shape[0]))}

    def features(self, meas):
        s = jnp.concatenate([self.nn_input.joint_features(meas.q), meas.qdot])
        return basis(self.basis, s, self.centers, self.width)

    def control(self, t, meas, ref, z):
        W = z["W"]
        r = filtered_errors(meas, ref, self.Lam).r
        phi = self.features(meas)
        f_hat = tmv(W, phi)
        W_norm = jnp.linalg.norm(W)
        tau = f_hat + mv(self.Kv, r) - robustifying_term(self.net.Kz, self.net.Zm, (W_norm,), r)
        W_dot = self.net.F * (jnp.outer(phi, r)
                              - e_modification(self.net.kappa, jnp.linalg.norm(r), W))
        return tau, {"W": W_dot}, {"W_norm": W_norm, "nn_output": f_hat}

    def diagnostics(self, plant, t, meas, ref, z):
        return tracking_lyapunov(plant, t, meas, filtered_errors(meas, ref, self.Lam).r)
