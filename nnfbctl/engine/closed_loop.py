"""The closed loop as pure functions of one trajectory: plant state ``x`` and controller state
``z`` integrated together; the logged signals computed from a state at a sample time."""

import jax
import jax.numpy as jnp

from nnfbctl.controllers.base import tracking_errors


def initial_state(plant, controller):
    return plant.initial_state(), controller.initial_state()


def right_hand_side(plant, controller, reference):
    uses_acceleration = getattr(controller, "uses_acceleration", False)

    def rhs(t, state):
        x, z = state
        meas, ref = plant.measure(t, x), reference(t)
        tau, z_dot, _ = controller.control(t, meas, ref, z)
        x_dot = plant.dynamics(t, x, tau)
        if uses_acceleration:
            z_dot = controller.adapt(t, meas, ref, z, plant.acceleration(x_dot))
        return x_dot, z_dot

    return rhs


def sample_signals(plant, controller, reference, t, state):
    """Signals logged at time ``t``: errors from the true state, ``tau`` as the controller
    computed it from its (possibly noisy) measurement, and the controller's own signals."""
    x, z = state
    ref = reference(t)
    tau, _, own = controller.control(t, plant.measure(t, x), ref, z)
    true = plant.true_measurement(x)
    e, _, r = tracking_errors(true, ref, controller.Lam)
    if hasattr(controller, "diagnostics"):
        own = {**own, **controller.diagnostics(plant, t, true, ref, z)}
    return {"q": true.q, "qdot": true.qdot, "qd": ref.qd, "e": e, "r": r, "tau": tau, **own}


def is_healthy(state, bound):
    """Finite and within ``bound`` in every component of the plant and controller state."""
    leaves = jax.tree_util.tree_leaves(state)
    ok = jnp.array(True)
    for leaf in leaves:
        ok = ok & jnp.all(jnp.isfinite(leaf)) & jnp.all(jnp.abs(leaf) <= bound)
    return ok
