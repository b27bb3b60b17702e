"""Adaptive-step reference solution with scipy's ``solve_ivp`` on the same (jitted) right-hand
side, for accuracy checks of the fixed-step runs. Not for stateful digital controllers."""

import time

import jax
import numpy as np
from jax.flatten_util import ravel_pytree
from scipy.integrate import solve_ivp

from nnfbctl.engine import closed_loop
from nnfbctl.engine.simulate import Trajectory, step_count


def flat_right_hand_side(plant, controller, reference):
    """``(f, y0, unravel)``: the closed loop on a flat state vector, compiled."""
    y0, unravel = ravel_pytree(closed_loop.initial_state(plant, controller))
    rhs = closed_loop.right_hand_side(plant, controller, reference)
    f = jax.jit(lambda t, y: ravel_pytree(rhs(t, unravel(y)))[0])
    return f, y0, unravel


def simulate_adaptive(plant, controller, reference, *, t_final=10.0, dt=1e-3, every=10,
                      rtol=1e-10, atol=1e-10, method="DOP853"):
    """Solve to tolerance and sample at the fixed-step run's logging times."""
    n_steps = step_count(t_final, dt, every)
    t_eval = np.arange(n_steps // every + 1) * every * dt
    start = time.perf_counter()
    f, y0, unravel = flat_right_hand_side(plant, controller, reference)
    f(0.0, y0).block_until_ready()
    compile_seconds = time.perf_counter() - start
    start = time.perf_counter()
    sol = solve_ivp(lambda t, y: np.asarray(f(t, y)), (0.0, t_final), np.asarray(y0),
                    method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    simulate_seconds = time.perf_counter() - start
    t = sol.t
    sample = jax.jit(jax.vmap(lambda ti, yi: closed_loop.sample_signals(
        plant, controller, reference, ti, unravel(yi))))
    nested = jax.device_get(sample(t, sol.y.T)) if len(t) else None
    signals, roles = closed_loop.flatten(nested) if nested is not None else ({}, {})
    return Trajectory(
        t=t,
        signals={k: np.asarray(v) for k, v in signals.items()},
        roles=roles,
        status="ok" if sol.status == 0 else "diverged",
        t_diverged=None if sol.status == 0 else float(t[-1] if len(t) else 0.0),
        compile_seconds=compile_seconds,
        simulate_seconds=simulate_seconds,
        info={"nfev": int(sol.nfev), "message": sol.message},
    )
