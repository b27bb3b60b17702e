"""Adaptive computed torque (Craig, Hsu & Sastry 1987 / Craig 1985 as in 004; CATALOG 3.2).

    tau = M_hat (qd'' + Kv e' + Kp e) + Vm_hat qdot + G_hat + F_hat
    theta_hat' = Gamma W^T(q, qdot, qddot) M_hat^{-1} B^T P e_vec,   e_vec = [e; e']

with ``W theta = M qddot + Vm qdot + G (+ F)`` (the regressor at ``zeta1 = qddot``,
``zeta2 = qdot``: the law needs the measured joint acceleration), the error system
``e_vec' = A e_vec + B M_hat^{-1} W theta~``, ``A = [[0, I], [-Kp, -Kv]]``, ``B = [0; I]``, and
``P`` from ``A^T P + P A = -Q``. The default ``Q = diag(Kp / 2, Kv - I / 2)`` gives 004's
``P = 0.5 [[Kp + Kv/2, I/2], [I/2, I]]`` for scalar gains (004 prints ``Kv + 0.5`` in ``Q``; the
Lyapunov equation gives ``Kv - 0.5``).

004 keeps the estimates in a given region by resetting them when they leave it: here the update
is zeroed where it would leave the box ``[lower, upper]`` (projection), and after every
integrator step an estimate outside the box is reset onto it, which keeps ``M_hat``
invertible.
"""

import jax.numpy as jnp
import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from nnfbctl.controllers.base import (
    FilteredErrorController,
    adaptation_gain,
    estimate_signals,
    filtered_errors,
    parameter_vector,
)
from nnfbctl.kernel.errors import ConfigError, numeric_array, show
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.protocols import zero_rate
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import solve_inertia


def error_system(Kp, Kv):
    n = Kp.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Kp, -Kv]])
    return A


def lyapunov_P(Kp, Kv, Q=None):
    """``P`` with ``A^T P + P A = -Q``; ``Q`` defaults to ``diag(Kp / 2, Kv - I / 2)`` (004)."""
    Kp, Kv = np.asarray(Kp), np.asarray(Kv)
    n = Kp.shape[0]
    if Q is None:
        Q = np.block([[0.5 * Kp, np.zeros((n, n))], [np.zeros((n, n)), Kv - 0.5 * np.eye(n)]])
    if np.linalg.eigvalsh(Q).min() <= 0:
        raise ConfigError("Q", "must be positive definite (the default needs Kv > I/2)")
    return solve_continuous_lyapunov(error_system(Kp, Kv).T, -Q)


def project_onto_box(theta, theta_dot, lower, upper):
    """Zero the components of ``theta_dot`` that push ``theta`` out of ``[lower, upper]``."""
    outward = ((theta <= lower) & (theta_dot < 0)) | ((theta >= upper) & (theta_dot > 0))
    return jnp.where(outward, 0.0, theta_dot)


@component
class AdaptiveComputedTorque(FilteredErrorController):
    model: object
    Kp: jnp.ndarray
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    Gamma: jnp.ndarray
    P: jnp.ndarray
    lower: jnp.ndarray
    upper: jnp.ndarray
    theta0: jnp.ndarray
    names: tuple = static(())
    estimate_friction: bool = static(False)

    requires = frozenset({"rigid_body_model", "acceleration"})

    @factory("controller")
    @classmethod
    def create(cls, plant, Kp, Kv, Lam, Gamma=10.0, theta0=(0.5, 1.5), lower=0.1, upper=10.0,
               Q=None, estimate_friction: bool = False):
        names = plant.model.parameter_names(estimate_friction)
        theta0 = parameter_vector("theta0", theta0, names)
        lower = parameter_vector("lower", lower, names)
        upper = parameter_vector("upper", upper, names)
        if not np.all(lower < upper):
            raise ConfigError("lower", f"must be below upper for every parameter {list(names)}")
        if not np.all((lower <= theta0) & (theta0 <= upper)):
            raise ConfigError("theta0", f"the box [lower, upper] = [{show(lower)}, "
                              f"{show(upper)}] excludes the initial estimate {show(theta0)}")
        P = lyapunov_P(Kp, Kv, None if Q is None else numeric_array("Q", Q, "a matrix"))
        return cls(plant.model, Kp, Kv, Lam, adaptation_gain("Gamma", Gamma, len(names)),
                   jnp.asarray(P), lower, upper, theta0, names, bool(estimate_friction))

    def initial_state(self):
        return self.theta0

    def after_step(self, theta):
        return jnp.clip(theta, self.lower, self.upper)

    def estimated_model(self, theta):
        return self.model.with_parameters(self.names, jnp.clip(theta, self.lower, self.upper))

    def control(self, t, meas, ref, z):
        err = filtered_errors(meas, ref, self.Lam)
        qddot_command = ref.qd_ddot + mv(self.Kv, err.edot) + mv(self.Kp, err.e)
        tau = self.estimated_model(z).inverse_dynamics(meas.q, meas.qdot, qddot_command)
        return tau, zero_rate(z), estimate_signals(self.names, z)

    def adapt(self, t, meas, ref, z, qddot):
        err = filtered_errors(meas, ref, self.Lam)
        W = self.model.regressor(meas.q, meas.qdot, qddot, meas.qdot, self.estimate_friction)
        M_hat = self.estimated_model(z).M(meas.q)
        n = err.e.shape[0]
        weighted_error = mv(self.P[n:, :], jnp.concatenate([err.e, err.edot]))  # B^T P e_vec
        theta_dot = mv(self.Gamma, W.T @ solve_inertia(M_hat, weighted_error))
        return project_onto_box(z, theta_dot, self.lower, self.upper)

    def diagnostics(self, plant, t, meas, ref, z):
        """Parameter error and the Lyapunov function ``V = e_vec^T P e_vec + theta~^T
        Gamma^-1 theta~`` of 004's derivation."""
        err = filtered_errors(meas, ref, self.Lam)
        theta_error = plant.model.parameter_vector(self.estimate_friction) - z
        e_vec = jnp.concatenate([err.e, err.edot])
        lyapunov = e_vec @ self.P @ e_vec + theta_error @ jnp.linalg.solve(self.Gamma,
                                                                           theta_error)
        return {"param_error_norm": jnp.linalg.norm(theta_error), "lyapunov": lyapunov}
