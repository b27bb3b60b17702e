"""Fixed-step integrators over pytree states (the sources' simulations are fixed-step)."""

import jax


def _axpy(a, x, y):
    return jax.tree_util.tree_map(lambda xi, yi: yi + a * xi, x, y)


def euler_step(f, t, y, dt):
    return _axpy(dt, f(t, y), y)


def rk4_step(f, t, y, dt):
    """Classical fourth-order Runge-Kutta."""
    k1 = f(t, y)
    k2 = f(t + dt / 2, _axpy(dt / 2, k1, y))
    k3 = f(t + dt / 2, _axpy(dt / 2, k2, y))
    k4 = f(t + dt, _axpy(dt, k3, y))
    return jax.tree_util.tree_map(
        lambda yi, a, b, c, d: yi + (dt / 6) * (a + 2 * b + 2 * c + d), y, k1, k2, k3, k4
    )


STEPPERS = {"rk4": rk4_step, "euler": euler_step}
