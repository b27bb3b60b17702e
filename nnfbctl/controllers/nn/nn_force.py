"""NN force/position controller for an arm on a rigid surface (002 Table 4, Fig. 8, its ref.
(27); Lewis, Jagannathan and Yesildirek 1999; McClamroch and Wang 1988).

On a plant with a contact surface (``plant=twolink_surface``: the tip on the wall, the
reduced-order coordinate ``y`` the tangential position, ``lambda`` the normal force, McClamroch
and Wang 1988) the tangential error ``e = yd - y``, ``r = edot + Lam e`` (002 eq. 3), and the
force error ``lambda_tilde = lambda - lambda_d`` from the force sensor. With the surface's
``L(q)`` (``qdot = L ydot``) and ``J(q) = d phi / dq`` computed from the known constraint
(002: "the selection matrix L and jacobian J are computed..."), Table 4 reads::

    tau = W^T sigma(V^T x) + Kv (L r) - J^T (lambda_d - Kf lambda_tilde) - v
    W'  = F sigma (L r)^T - F sigma' V^T x (L r)^T - kappa F ||L r|| W
    V'  = G x (sigma'^T W (L r))^T - kappa G ||L r|| V
    v   = -Kz (||Z|| + Zm) (L r)

(Table 4 writes ``r`` in the robustifying term, which must be the joint-space ``L r`` to be
added to ``tau``). ``Kv`` here is the 2 x 2 joint-space gain ``Kv_joint I`` (``L r`` is a
joint-space vector), ``Lam`` the gain of the tangential coordinate. The plant's convention is
``M qddot + ... = tau + J^T lambda`` with ``lambda > 0`` pressing, for which the term
``-J^T lambda_d`` presses with ``lambda_d``. NN input ``x = [1, e, edot, yd, yd', yd'']`` (002
eq. 22 in the tangential coordinate, which fixes ``q`` on the surface), ``W(0) = 0``, ``V(0)``
as Table 1's.

Logged: ``W_norm``, ``V_norm``, ``nn_output``, the measured ``force_error``; the plant logs the
instantaneous ``contact_force`` and the ``constraint_drift``.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import FilteredErrorController
from nnfbctl.controllers.nn.lewis_nn import NetGains, tuned_net
from nnfbctl.kernel.errors import (
    require_integer,
    require_nonnegative,
    require_positive,
    require_seed,
)
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.networks.inputs import plain_input
from nnfbctl.networks.sigmoid import random_hidden_weights

SURFACE_OUTPUTS = ("y", "ydot", "joint_q", "force")


def tangential_errors(meas, ref, Lam):
    e = ref.qd - meas.y
    edot = ref.qd_dot - meas.ydot
    return e, edot, edot + mv(Lam, e)


@component
class NNForce(FilteredErrorController):
    wall: object  # the surface's geometry (L, J)
    Lam: jnp.ndarray
    Kv_joint: float
    force_desired: float
    Kf: float
    net: NetGains
    V0: jnp.ndarray

    needs = SURFACE_OUTPUTS

    requires = frozenset({"contact_surface"})

    @factory("controller")
    @classmethod
    def create(cls, plant, Lam, Kv_joint: float = 20.0, force_desired: float = 10.0,
               Kf: float = 20.0, hidden: int = 10, F: float = 50.0, G: float = 10.0,
               kappa: float = 0.1, Kz: float = 0.1, Zm: float = 20.0,
               V_init_scale: float = 1.0, seed: int = 0):
        wall = plant.wall
        for key, value in (("Kv_joint", Kv_joint), ("F", F), ("G", G), ("kappa", kappa)):
            require_positive(key, value)
        for key, value in (("force_desired", force_desired), ("Kf", Kf), ("Kz", Kz),
                           ("Zm", Zm), ("V_init_scale", V_init_scale)):
            require_nonnegative(key, value)
        require_integer("hidden", hidden, 1)
        require_seed("seed", seed)
        V0 = random_hidden_weights(5 * plant.n_joints + 1, hidden, V_init_scale, seed)
        scalars = (jnp.asarray(v, float) for v in (Kv_joint, force_desired, Kf))
        return cls(wall, Lam, *scalars, NetGains.create(F, G, kappa, Kz, Zm), V0)

    @property
    def hidden(self):
        return self.V0.shape[1]

    def initial_state(self):
        return {"W": jnp.zeros((self.hidden + 1, 2)), "V": self.V0}

    def tracking_signals(self, meas, ref):
        e, _, r = tangential_errors(meas, ref, self.Lam)
        return {"e": e, "r": r}

    def control(self, t, meas, ref, z):
        W, V = z["W"], z["V"]
        e, edot, r = tangential_errors(meas, ref, self.Lam)
        q = meas.joint_q
        Lr = self.wall.tangent_map(q)[:, 0] * r[0]
        J = self.wall.constraint_jacobian(q)[0]
        force_error = meas.force[0] - self.force_desired
        net = tuned_net(W, V, plain_input(e, edot, ref), Lr, self.net)
        tau = (net.output + self.Kv_joint * Lr
               - J * (self.force_desired - self.Kf * force_error) - net.robustifying)
        signals = {"W_norm": net.W_norm, "V_norm": net.V_norm, "nn_output": net.output,
                   "force_error": force_error}
        return tau, {"W": net.W_dot, "V": net.V_dot}, signals
