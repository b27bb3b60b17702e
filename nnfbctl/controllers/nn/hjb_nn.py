"""HJB-optimal NN robot controller (002 eqs. 49-56; Kim, Lewis and Dawson 2000).

The user gives the performance measure ``J = int (z^T Q z + u^T R u) / 2 dt`` (002 eqs. 45-46)
on the state ``z = [e, r]`` (eq. 49) and the input-related term ``u = f(x) - tau`` (eq. 50),
with ``Q`` partitioned as (eq. 55)::

    Q = [[Q11, Q12], [Q12^T, Q22]]

The value function ``V(z, t) = z^T P(q) z / 2`` with ``P = diag(K, M(q))`` (eq. 51) solves the
HJB equation for the arm when (eqs. 52-54, and ``R^-1 = Q22``)::

    K = -(Q12 + Q12^T) / 2,    Lam_s^T K + K Lam_s = Q11,    Lam = Lam_s + K^-1 Z

(``Lam_s`` symmetric, from the Lyapunov equation; ``Z`` any antisymmetric matrix, so ``Lam``
need not be symmetric). The controller (eq. 56), with the one-layer NN of 002 ("a one-layer
FLNN is used here") on the fixed basis of :mod:`nnfbctl.networks.fixed_basis`, tuned as in Table 1
(output layer) and the robustifying term of Table 1::

    tau = W^T phi(x) + R^-1 (edot + Lam e) - v,    W' = F phi r^T - kappa F ||r|| W,
    v = -Kz (||W|| + Zm) r

NN input ``x = [1, e, edot, qd, qd', qd'']`` (002 eq. 22). Refused: ``Q11``, ``Q22`` not
symmetric positive definite, a ``Q12`` whose ``K`` is not positive definite or that makes
``Q`` indefinite, a ``Q11`` whose ``Lam_s`` is not positive definite, a ``Z`` that is not
antisymmetric, an ``R`` given and not equal to ``Q22^-1``, any of them of the wrong size.
``gains.Kv`` and ``gains.Lam`` are not used: ``R^-1`` and ``Lam`` follow from ``Q``.

Logged: ``W_norm``, ``nn_output``; diagnostics ``value_function`` ``z^T P z / 2`` with the
plant's true ``M(q)`` (the Lyapunov function of the closed loop, 002 after eq. 56).
"""

import jax.numpy as jnp
import numpy as np
import scipy.linalg

from nnfbctl.controllers.base import FilteredErrorController, tracking_errors
from nnfbctl.controllers.nn.lewis_nn import OneLayerGains
from nnfbctl.kernel.errors import (
    ConfigError,
    gain_matrix,
    require_integer,
    require_nonnegative,
    require_positive,
    require_seed,
    show,
)
from nnfbctl.kernel.linalg import mv, tmv
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.networks.fixed_basis import (
    basis,
    one_layer_rate,
    smallest_eigenvalue,
    square_matrix,
)
from nnfbctl.networks.inputs import plain_input
from nnfbctl.networks.sigmoid import random_hidden_weights
from nnfbctl.networks.tuning import robustifying_term


def hjb_design(Q11, Q12, Q22, Z, R=None):
    """``(K, Lam, R_inv)`` of 002 eqs. 52-55 from the partition of ``Q`` (``n x n`` arrays),
    or a :class:`ConfigError` naming the key that makes the design impossible."""
    n = Q11.shape[0]
    Q = np.block([[Q11, Q12], [Q12.T, Q22]])
    if np.linalg.eigvalsh(Q).min() <= 0:
        raise ConfigError("Q12", f"Q = [[Q11, Q12], [Q12^T, Q22]] must be positive definite "
                          f"(002 eq. 55); with Q12 = {show(Q12)} its smallest eigenvalue is "
                          f"{np.linalg.eigvalsh(Q).min():.3g}")
    K = -(Q12 + Q12.T) / 2
    if smallest_eigenvalue(K) <= 0:
        raise ConfigError("Q12", f"K = -(Q12 + Q12^T)/2 must be positive definite (002 eq. 52), "
                          f"got Q12 = {show(Q12)}")
    if not np.allclose(Z, -Z.T):
        raise ConfigError("Z", f"must be antisymmetric (Z^T = -Z, 002 eq. 54), got {show(Z)}")
    # K Lam_s + Lam_s K = Q11 with K symmetric is the Lyapunov equation A X + X A^T = Q, A = K
    Lam_s = scipy.linalg.solve_continuous_lyapunov(K, Q11)
    Lam_s = (Lam_s + Lam_s.T) / 2
    if smallest_eigenvalue(Lam_s) <= 0:
        raise ConfigError("Q11", f"Lam_s solving Lam_s^T K + K Lam_s = Q11 (002 eq. 53) must be "
                          f"positive definite, got {show(np.round(Lam_s, 6))}")
    Lam = Lam_s + np.linalg.solve(K, Z)
    R_inv = Q22
    if R is not None and not np.allclose(R @ Q22, np.eye(n), rtol=1e-6, atol=1e-9):
        raise ConfigError("R", f"must be Q22^-1 = {show(np.round(np.linalg.inv(Q22), 9))} "
                          f"(002: R^-1 = Q22), or null; got {show(R)}")
    return K, Lam, R_inv


@component
class HJBNN(FilteredErrorController):
    Lam: jnp.ndarray
    K: jnp.ndarray
    R_inv: jnp.ndarray
    net: OneLayerGains
    V: jnp.ndarray  # fixed input weights of the basis

    requires = frozenset({"rigid_body_model"})

    @factory("controller")
    @classmethod
    def create(cls, plant, Q11=10.0, Q12=-1.0, Q22=20.0, Z=0.0, R=None, hidden: int = 10,
               F: float = 50.0, kappa: float = 0.1, Kz: float = 0.1, Zm: float = 20.0,
               V_init_scale: float = 1.0, seed: int = 0):
        n = plant.n_joints
        Q11 = gain_matrix("Q11", Q11, n)
        Q22 = gain_matrix("Q22", Q22, n)
        Q12 = square_matrix("Q12", Q12, n)
        Z = square_matrix("Z", Z, n)
        if R is not None:
            R = gain_matrix("R", R, n)
        for key, value in (("F", F), ("kappa", kappa)):
            require_positive(key, value)
        for key, value in (("Kz", Kz), ("Zm", Zm), ("V_init_scale", V_init_scale)):
            require_nonnegative(key, value)
        require_integer("hidden", hidden, 1)
        require_seed("seed", seed)
        K, Lam, R_inv = hjb_design(Q11, Q12, Q22, Z, R)
        V = random_hidden_weights(5 * n + 1, hidden, V_init_scale, seed)
        return cls(jnp.asarray(Lam), jnp.asarray(K), jnp.asarray(R_inv),
                   OneLayerGains.create(F, kappa, Kz, Zm), V)

    def initial_state(self):
        return {"W": jnp.zeros((self.V.shape[1] + 1, self.K.shape[0]))}

    def control(self, t, meas, ref, z):
        W = z["W"]
        e, edot, r = tracking_errors(meas, ref, self.Lam)
        phi = basis(self.V, plain_input(e, edot, ref))
        f_hat = tmv(W, phi)
        W_norm = jnp.linalg.norm(W)
        tau = f_hat + mv(self.R_inv, r) - robustifying_term(self.net.Kz, self.net.Zm, (W_norm,), r)
        W_dot = one_layer_rate(self.net.F, self.net.kappa, phi, r, W)
        return tau, {"W": W_dot}, {"W_norm": W_norm, "nn_output": f_hat}

    def diagnostics(self, plant, t, meas, ref, z):
        e, _, r = tracking_errors(meas, ref, self.Lam)
        value = 0.5 * (e @ self.K @ e + r @ plant.model.M(meas.q) @ r)
        return {"value_function": value}
