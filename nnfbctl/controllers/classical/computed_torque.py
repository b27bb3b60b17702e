"""Computed-torque control (CATALOG 3.1; 004 "approximate computed torque").

``tau = M_hat(q) (qd'' + Kv edot + Kp e) + Vm_hat(q, qdot) qdot + G_hat(q) + F_hat(qdot)``

``ct`` uses the true model, giving the exactly linear error dynamics
``e'' + Kv e' + Kp e = 0``. ``ct_approx`` uses a nominal model with estimated masses
(004: m1_hat = 0.85, m2_hat = 2.2); the mismatch acts as a persistent disturbance, so the error
stays bounded but does not vanish.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import NO_STATE, FilteredErrorController, tracking_errors
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory


@component
class ComputedTorque(FilteredErrorController):
    model: object
    Kp: jnp.ndarray
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    log_masses: bool = static(False)

    requires = frozenset({"rigid_body_model"})

    @factory("controller")
    @classmethod
    def exact(cls, plant, Kp, Kv, Lam):
        """``ct``: the plant's own (nominal, no payload) model."""
        return cls(plant.model, Kp, Kv, Lam)

    @factory("controller")
    @classmethod
    def approximate(cls, plant, Kp, Kv, Lam, m1_hat: float = 0.85, m2_hat: float = 2.2):
        """``ct_approx``: the plant's structure with estimated masses."""
        masses = plant.model.mass_parameters
        if masses != ("m1", "m2"):
            raise ConfigError("m1_hat", "ct_approx estimates the link masses m1, m2 of a two-link "
                              f"arm; this plant's parameters are {plant.model.parameter_names()}"
                              " (use controller=robust with nominal: {...} for another plant)")
        model = plant.model.with_parameters(masses, (m1_hat, m2_hat))
        return cls(model, Kp, Kv, Lam, log_masses=True)

    def initial_state(self):
        return NO_STATE

    def control(self, t, meas, ref, z):
        e, edot, _ = tracking_errors(meas, ref, self.Lam)
        qddot_command = ref.qd_ddot + mv(self.Kv, edot) + mv(self.Kp, e)
        tau = self.model.inverse_dynamics(meas.q, meas.qdot, qddot_command)
        signals = {}
        if self.log_masses:
            names = self.model.mass_parameters
            signals = {f"{name}_hat": value for name, value in
                       zip(names, self.model.parameter_values(names))}
        return tau, NO_STATE, signals
