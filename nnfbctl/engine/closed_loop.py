"""The closed loop as pure functions of one trajectory: plant state ``x`` and controller state
``z`` integrated together; the logged signals computed from a state at a sample time."""

import jax
import jax.numpy as jnp


def initial_state(plant, controller):
    return plant.initial_state(), controller.initial_state()


def right_hand_side(plant, controller, reference):
    def rhs(t, state):
        x, z = state
        meas, ref = plant.measure(t, x), reference(t)
        u, z_dot, _ = controller.control(t, meas, ref, z)
        x_dot = plant.dynamics(t, x, u)
        if controller.uses_acceleration:
            z_dot = controller.adapt(t, meas, ref, z, plant.acceleration(x_dot))
        return x_dot, z_dot

    return rhs


def sample_signals(plant, controller, reference, t, state):
    """Signals logged at time ``t``, by the names the components declare: the plant's true
    outputs, the reference, the controller's tracking signals from the true outputs, the input
    as the controller computed it from its (possibly noisy) measurement, the controller's own
    signals and its diagnostics."""
    x, z = state
    ref = reference(t)
    u, _, own = controller.control(t, plant.measure(t, x), ref, z)
    true = plant.true_measurement(x)
    return {**plant.logged_outputs(x), **reference.logged(ref),
            **controller.tracking_signals(true, ref), plant.input_name: u, **own,
            **controller.diagnostics(plant, t, true, ref, z)}


def is_healthy(state, bound):
    """Finite and within ``bound`` in every component of the plant and controller state."""
    leaves = jax.tree_util.tree_leaves(state)
    ok = jnp.array(True)
    for leaf in leaves:
        ok = ok & jnp.all(jnp.isfinite(leaf)) & jnp.all(jnp.abs(leaf) <= bound)
    return ok
