"""What the actuator compensators share (Selmic & Lewis 2000; Lewis, Campos & Selmic 2002): a
tracking law of the sources that computes the torque the plant should get, ``tau_des``, and a
compensator between it and the actuator.

The tracking law is the Lewis NN controller (``tracking: nn``, 002 Table 1, as in the sources'
simulations) or PD on the filtered error (``tracking: pd``), with the run's gains; its state,
tuning, tracking signals and diagnostics are its own, kept under ``z["tracking"]``.
"""

import jax.numpy as jnp

from nnfbctl.actuators.actuated import actuator_of
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.protocols import Controller

TRACKING_LAWS = ("nn", "pd")


def tracking_law(name, Kv, Lam, seed):
    """The tracking controller named by ``tracking`` (its constants at their defaults)."""
    from nnfbctl.controllers.classical.pd import PD
    from nnfbctl.controllers.nn.lewis_nn import LewisNN

    if name == "nn":
        return LewisNN.create(Kv, Lam, seed=seed)
    if name == "pd":
        return PD.create(Kv, Lam)
    raise ConfigError("tracking", f"must be one of {list(TRACKING_LAWS)}, got {name!r}")


def actuator_option(actuator):
    """The ``actuator`` option an actuator was built from (``none`` for the ideal one)."""
    return "none" if actuator is None else type(actuator).__name__.lower()


def require_actuator(plant, compensator, allowed):
    """Refuse a compensator in front of an actuator it was not designed for."""
    option = actuator_option(actuator_of(plant))
    if option not in allowed:
        wanted = " or ".join(f"actuator={a}" for a in allowed)
        raise ConfigError(None, f"{compensator} compensates {wanted}, not actuator={option}")


class ActuatorCompensator(Controller):
    """A compensator wrapping ``self.tracking``: subclasses add their own state beside
    ``z["tracking"]`` and turn ``tau_des`` into the actuator's command."""

    def tracking_torque(self, t, meas, ref, z):
        """``(tau_des, tracking state rate, tracking signals)`` of the wrapped law."""
        return self.tracking.control(t, meas, ref, z["tracking"])

    @property
    def Lam(self):
        return self.tracking.Lam

    def tracking_signals(self, meas, ref):
        return self.tracking.tracking_signals(meas, ref)

    def diagnostics(self, plant, t, meas, ref, z):
        return self.tracking.diagnostics(plant, t, meas, ref, z["tracking"])


def per_joint_norms(W):
    """``||W[:, j]||`` for each column (one joint's network)."""
    return jnp.sqrt(jnp.sum(W**2, axis=0))
