"""NN backstepping controllers for arms with drive dynamics (000 "Backstepping Design", "Neural
network backstepping controller for Flexible-Joint robot arm"; 002 Fig. 9). The seeds give the
structure only; the designs follow Kwan, Lewis & Dawson 1998 (RLED) and Kwan & Lewis 2000
(backstepping with NNs, the flexible-joint arm among its examples), also in Lewis, Jagannathan &
Yesildirek 1999 (docs/sources.md).

Both designs have two loops with one two-layer NN each, tuned by the law of
:mod:`nnfbctl.controllers.nn.lewis_nn` (:func:`~nnfbctl.controllers.nn.lewis_nn.tuned_net`):

1. Outer loop: NN#1 is Lewis's tracking controller of 002 Table 1 on the link error
   ``r = edot + Lam e``; its output ``tau_d = W1^T sigma(V1^T x1) + Kv r - v1`` is the link
   torque the drive should produce (the virtual control), with ``x1`` the input of ``nn``.
2. Inner loop: NN#2 (input ``x2``: the outer loop's signals and the drive's measured states) is
   tuned on the inner error, the drive's deviation from producing ``tau_d``, and gives the
   plant's input. It learns the drive's unknown dynamics, including the derivative of the
   virtual control: no regression functions are needed (000).

``nn_backstepping`` (``plant=rled``, CATALOG 1.5): the desired current is
``i_d = K_T_nom^{-1} tau_d`` and the inner error ``eta = i_d - i`` obeys
``L eta' = F(X) - u_e`` with ``F(X) = L i_d' + R i + K_B qdot`` unknown (000); the voltage is
``u_e = W2^T sigma(V2^T x2) + K_eta eta - v2`` with ``W2, V2`` tuned on ``eta``. Unlike the
published designs, the term that cancels the coupling ``K_T eta`` in the Lyapunov derivative
is left out (it needs ``K_T``); a large ``K_eta`` dominates it.

``nn_flexjoint_backstepping`` (``plant=flexjoint``, CATALOG 1.7): the spring torque is the
link's input, so the desired motor angle is ``theta_d = q + K_nom^{-1} tau_d``. The motor is of
second order, so the inner error is a filtered error of its own,
``r_m = (theta_d' - motor_velocity) + Lam_m (theta_d - motor_angle)``, and the motor torque is
``u = K_nom (motor_angle - q) + Kv_m r_m + W2^T sigma(V2^T x2) - v2`` (the measured spring
torque with the nominal stiffness, then the NN) with ``W2, V2`` tuned on ``r_m``. The
derivative ``theta_d'`` of the virtual control is taken from a first-order command filter of
time constant ``T_f`` (its state ``theta_f`` is the controller's), as in dynamic surface control
(Swaroop, Hedrick, Yip & Gerdes 2000), where the published design differentiates the virtual
control (which needs the link acceleration).
"""

from abc import abstractmethod

import jax.numpy as jnp

from nnfbctl.controllers.base import FilteredErrorController, tracking_errors
from nnfbctl.controllers.nn.lewis_nn import (
    NetGains,
    check_net,
    initial_hidden_weights,
    tuned_net,
)
from nnfbctl.kernel.errors import gain_matrix, require_positive, require_seed
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.networks.inputs import plain_input
from nnfbctl.networks.sigmoid import with_bias
from nnfbctl.plants.driven import positive_per_joint

NET_KEYS = ("hidden", "F", "G", "kappa", "Kz", "Zm")


def two_nets(n_outer_inputs, n_inner_inputs, outer, inner, V_init_scale, seed):
    """Checked constants and ``V(0)`` of NN#1 and NN#2: ``outer`` holds the values of
    ``NET_KEYS`` (the keys of ``controller=nn``), ``inner`` those of NN#2 (``inner_<key>``)."""
    outer, inner = dict(zip(NET_KEYS, outer)), dict(zip(NET_KEYS, inner))
    check_net(V_init_scale=V_init_scale, **outer)
    check_net("inner_", **inner)
    require_seed("seed", seed)
    V1 = initial_hidden_weights(n_outer_inputs, outer["hidden"], V_init_scale, seed)
    V2 = initial_hidden_weights(n_inner_inputs, inner["hidden"], V_init_scale, seed + 1)
    gains = [NetGains.create(*(net[key] for key in NET_KEYS[1:])) for net in (outer, inner)]
    return (*gains, V1, V2)


class TwoNetBackstepping(FilteredErrorController):
    """What both designs share: the nets' state and the outer loop. A subclass has the fields
    ``Kv``, ``Lam``, ``outer``, ``inner`` (:class:`NetGains`), ``V1_0``, ``V2_0`` and
    implements :meth:`inner_loop`."""

    def net_state(self):
        n = self.Kv.shape[0]
        return {"W1": jnp.zeros((self.V1_0.shape[1] + 1, n)), "V1": self.V1_0,
                "W2": jnp.zeros((self.V2_0.shape[1] + 1, n)), "V2": self.V2_0}

    def initial_state(self):
        return self.net_state()

    def control(self, t, meas, ref, z):
        e, edot, r = tracking_errors(meas, ref, self.Lam)
        x1 = plain_input(e, edot, ref)
        outer = tuned_net(z["W1"], z["V1"], x1, r, self.outer)
        tau_d = outer.output + mv(self.Kv, r) - outer.robustifying
        u, inner_error, x2, own_rate, own = self.inner_loop(meas, x1, tau_d, z)
        inner = tuned_net(z["W2"], z["V2"], x2, inner_error, self.inner)
        u = u + inner.output - inner.robustifying
        rate = {"W1": outer.W_dot, "V1": outer.V_dot, "W2": inner.W_dot, "V2": inner.V_dot,
                **own_rate}
        signals = {"W_norm": outer.W_norm, "V_norm": outer.V_norm, "nn_output": outer.output,
                   "inner_W_norm": inner.W_norm, "inner_V_norm": inner.V_norm,
                   "inner_nn_output": inner.output, **own}
        return u, rate, signals

    @abstractmethod
    def inner_loop(self, meas, x1, tau_d, z):
        """``(u_linear, inner_error, x2, rates, signals)``: the inner loop's linear part of the
        input, its error (NN#2 is tuned on it), NN#2's input, the rates of the subclass's own
        states and its logged signals."""


@component
class NNBackstepping(TwoNetBackstepping):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    K_eta: jnp.ndarray
    torque_constant: jnp.ndarray
    outer: NetGains
    inner: NetGains
    V1_0: jnp.ndarray
    V2_0: jnp.ndarray

    needs = ("q", "qdot", "i")

    @factory("controller")
    @classmethod
    def create(cls, Kv, Lam, K_eta=50.0, torque_constant=1.0, hidden: int = 10,
               F: float = 50.0, G: float = 10.0, kappa: float = 0.1, Kz: float = 0.1,
               Zm: float = 20.0, inner_hidden: int = 10, inner_F: float = 50.0,
               inner_G: float = 10.0, inner_kappa: float = 0.1, inner_Kz: float = 0.1,
               inner_Zm: float = 20.0, V_init_scale: float = 1.0, seed: int = 0):
        n = Kv.shape[0]
        K_eta = jnp.asarray(gain_matrix("K_eta", K_eta, n))
        torque_constant = positive_per_joint("torque_constant", torque_constant, n)
        nets = two_nets(5 * n + 1, 7 * n + 1, (hidden, F, G, kappa, Kz, Zm),
                        (inner_hidden, inner_F, inner_G, inner_kappa, inner_Kz, inner_Zm),
                        V_init_scale, seed)
        return cls(Kv, Lam, K_eta, torque_constant, *nets)

    def inner_loop(self, meas, x1, tau_d, z):
        i_d = tau_d / self.torque_constant
        eta = i_d - meas.i
        x2 = with_bias(jnp.concatenate([x1[1:], meas.i, i_d]))
        return mv(self.K_eta, eta), eta, x2, {}, {"i_d": i_d, "current_error": eta}


@component
class NNFlexJointBackstepping(TwoNetBackstepping):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    Kv_motor: jnp.ndarray
    Lam_motor: jnp.ndarray
    stiffness: jnp.ndarray
    T_f: jnp.ndarray
    outer: NetGains
    inner: NetGains
    V1_0: jnp.ndarray
    V2_0: jnp.ndarray

    needs = ("q", "qdot", "motor_angle", "motor_velocity")

    @factory("controller")
    @classmethod
    def create(cls, Kv, Lam, Kv_motor=20.0, Lam_motor=20.0, stiffness=100.0,
               T_f: float = 0.01, hidden: int = 10, F: float = 50.0, G: float = 10.0,
               kappa: float = 0.1, Kz: float = 0.1, Zm: float = 20.0, inner_hidden: int = 10,
               inner_F: float = 50.0, inner_G: float = 10.0, inner_kappa: float = 0.1,
               inner_Kz: float = 0.1, inner_Zm: float = 20.0, V_init_scale: float = 1.0,
               seed: int = 0):
        n = Kv.shape[0]
        Kv_motor, Lam_motor = (jnp.asarray(gain_matrix(key, value, n)) for key, value in
                               (("Kv_motor", Kv_motor), ("Lam_motor", Lam_motor)))
        stiffness = positive_per_joint("stiffness", stiffness, n)
        require_positive("T_f", T_f)
        nets = two_nets(5 * n + 1, 9 * n + 1, (hidden, F, G, kappa, Kz, Zm),
                        (inner_hidden, inner_F, inner_G, inner_kappa, inner_Kz, inner_Zm),
                        V_init_scale, seed)
        return cls(Kv, Lam, Kv_motor, Lam_motor, stiffness, jnp.asarray(T_f, float), *nets)

    def initial_state(self):
        return {**self.net_state(), "theta_f": jnp.zeros(self.Kv.shape[0])}

    def inner_loop(self, meas, x1, tau_d, z):
        theta_d = meas.q + tau_d / self.stiffness
        theta_d_dot = (theta_d - z["theta_f"]) / self.T_f
        eta = theta_d - meas.motor_angle
        r_motor = theta_d_dot - meas.motor_velocity + mv(self.Lam_motor, eta)
        x2 = with_bias(jnp.concatenate([x1[1:], meas.motor_angle, meas.motor_velocity,
                                        theta_d, theta_d_dot]))
        signals = {"motor_angle_desired": theta_d, "motor_angle_error": eta,
                   "motor_r": r_motor}
        spring = self.stiffness * (meas.motor_angle - meas.q)
        u = spring + mv(self.Kv_motor, r_motor)
        return u, r_motor, x2, {"theta_f": theta_d_dot}, signals
