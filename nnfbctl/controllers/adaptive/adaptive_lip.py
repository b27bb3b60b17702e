"""Adaptive control of a plant linear in its parameters (000 "Adaptive Control", LIP; and the
inertia-related adaptive controller of Slotine & Li, 004; CATALOG 3.2).

    tau = known + Y(q, qdot, zeta1, zeta2) theta_hat + Kv r,      theta_hat' = Gamma Y^T r

with ``Y theta + known = M zeta1 + Vm zeta2 + G (+ F)``, ``zeta1 = qd'' + Lam e'``,
``zeta2 = qd' + Lam e``. On ``linear2`` this is 000's ``v = W_hat^T phi(x) + Kv r``,
``W_hat' = F phi r^T`` with ``phi = [ydot, y]`` (the known part ``zeta1 = yd'' + Lam e'`` is the
auxiliary input); on the two-link arm ``Y`` is the mass regressor of Slotine & Li (with the
friction columns when ``estimate_friction``). The two names are one law; ``adaptive_lip`` and
``slotine_li`` are two configs of this class.

Diagnostics: ``<name>_hat``, the parameter error ``param_error_norm`` and the Lyapunov function
``V = r^T M r / 2 + theta~^T Gamma^-1 theta~ / 2`` (non-increasing: ``V' = -r^T Kv r``), and the
regressor for the persistence-of-excitation level.

What to expect of the estimates: ``V' = -r^T Kv r`` makes ``r -> 0`` and bounds
``|theta~|^2 <= 2 lambda_max(Gamma) V(0)``, but ``theta_hat -> theta`` only where ``Y`` along the
run is persistently exciting (000 PE condition). The friction columns ``qdot``, ``sign(qdot)``
(evaluated at the measured ``qdot``, as the plant's ``F``) are nearly collinear on smooth
references, so they are the least excited: started away from the reference, the start-up ``r``
drives the friction estimates far off, of either sign (viscous ones to about -5 on ``qd = sin
t`` with ``Gamma = 10``, to tens with a large ``Gamma`` on them, the same with the plant's friction
off), and they return over minutes. ``experiments/adaptive_friction.yaml`` (the multisine, the arm
starting on it) shows them converging to the truth.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import (
    FilteredErrorController,
    adaptation_gain,
    estimate_signals,
    filtered_errors,
    parameter_vector,
)
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory


@component
class AdaptiveLIP(FilteredErrorController):
    model: object
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    Gamma: jnp.ndarray
    Gamma_inv: jnp.ndarray
    theta0: jnp.ndarray
    names: tuple = static(())
    estimate_friction: bool = static(False)

    requires = frozenset({"rigid_body_model"})

    @factory("controller")
    @classmethod
    def create(cls, plant, Kv, Lam, Gamma=10.0, theta0=0.0, estimate_friction: bool = False):
        names = plant.model.parameter_names(estimate_friction)
        Gamma = adaptation_gain("Gamma", Gamma, len(names))
        return cls(plant.model, Kv, Lam, Gamma, jnp.linalg.inv(Gamma),
                   parameter_vector("theta0", theta0, names), names, bool(estimate_friction))

    def initial_state(self):
        return self.theta0

    def regressor(self, meas, err):
        return self.model.regressor(meas.q, meas.qdot, err.zeta1, err.zeta2,
                                    self.estimate_friction)

    def control(self, t, meas, ref, z):
        err = filtered_errors(meas, ref, self.Lam)
        Y = self.regressor(meas, err)
        known = self.model.known_terms(meas.q, meas.qdot, err.zeta1, err.zeta2)
        tau = known + mv(Y, z) + mv(self.Kv, err.r)
        theta_dot = mv(self.Gamma, Y.T @ err.r)
        return tau, theta_dot, {**estimate_signals(self.names, z), "regressor": Y}

    def diagnostics(self, plant, t, meas, ref, z):
        err = filtered_errors(meas, ref, self.Lam)
        theta_error = plant.model.parameter_vector(self.estimate_friction) - z
        M = plant.model_at(t).M(meas.q)
        lyapunov = 0.5 * err.r @ M @ err.r + 0.5 * theta_error @ self.Gamma_inv @ theta_error
        return {"param_error_norm": jnp.linalg.norm(theta_error), "lyapunov": lyapunov}
