"""Fixed-step integrators over pytree states (the sources' simulations are fixed-step).

With ``has_aux`` the right-hand side returns ``(derivative, aux)`` and the step returns
``(next state, aux of the first stage)``: the closed loop's signals at the step's start, at no
extra evaluation."""

import jax
import jax.numpy as jnp


def _axpy(a, x, y):
    return jax.tree_util.tree_map(lambda xi, yi: yi + a * xi, x, y)


def euler_step(f, t, y, dt, has_aux=False):
    k1, aux = f(t, y) if has_aux else (f(t, y), None)
    y_next = _axpy(dt, k1, y)
    return (y_next, aux) if has_aux else y_next


def rk4_step(f, t, y, dt, has_aux=False):
    """Classical fourth-order Runge-Kutta."""
    k1, aux = f(t, y) if has_aux else (f(t, y), None)
    g = (lambda s, v: f(s, v)[0]) if has_aux else f
    k2 = g(t + dt / 2, _axpy(dt / 2, k1, y))
    k3 = g(t + dt / 2, _axpy(dt / 2, k2, y))
    k4 = g(t + dt, _axpy(dt, k3, y))
    y_next = jax.tree_util.tree_map(
        lambda yi, a, b, c, d: yi + (dt / 6) * (a + 2 * b + 2 * c + d), y, k1, k2, k3, k4
    )
    return (y_next, aux) if has_aux else y_next


def rk4_step_rolled(f, t, y, dt, has_aux=False):
    """:func:`rk4_step` with its last three stages as one loop body (``lax.scan`` of length 3
    over the stage offsets ``dt/2, dt/2, dt`` and weights ``2, 2, 1``): the same sums in the same
    order, but XLA is given the closed loop twice instead of four times. The engine's ``rk4``:
    for one trajectory it halves the compilation of a six-link arm (4.9 s to 2.3 s, W1 1.8 s to
    1.2 s) at the same or better speed; for a batch (the members-last evaluation maps the loop's
    body) it compiles 2-3 times faster and runs about twice as fast (64 W1 members: 1.7-2.0 s
    to 0.92 s warm; 64 W3 members: 12.5 s to 6-8 s). Results agree with :func:`rk4_step` to
    round-off (fusion differs), not bit for bit."""
    k1, aux = f(t, y) if has_aux else (f(t, y), None)
    g = (lambda s, v: f(s, v)[0]) if has_aux else f

    def stage(carry, offset_weight):
        k, total = carry
        offset, weight = offset_weight
        k = g(t + offset, _axpy(offset, k, y))
        return (k, jax.tree_util.tree_map(lambda a, b: a + weight * b, total, k)), None

    offsets = jnp.stack([jnp.asarray(dt / 2), jnp.asarray(dt / 2), jnp.asarray(dt)])
    (_, total), _ = jax.lax.scan(stage, (k1, k1), (offsets, jnp.asarray([2.0, 2.0, 1.0])))
    y_next = jax.tree_util.tree_map(lambda yi, s: yi + (dt / 6) * s, y, total)
    return (y_next, aux) if has_aux else y_next


def map_step(f, t, y, dt, has_aux=False):
    """One iteration of a discrete-time plant: ``f`` returns the next state, not a rate (the
    engine runs its controller once per iteration, see ``simulate.sampling_plan``)."""
    y_next, aux = f(t, y) if has_aux else (f(t, y), None)
    return (y_next, aux) if has_aux else y_next


STEPPERS = {"rk4": rk4_step_rolled, "euler": euler_step, "map": map_step}
