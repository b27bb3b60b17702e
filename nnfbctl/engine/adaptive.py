"""Adaptive-step reference solution with scipy's DOP853 on the same (jitted) right-hand side, for
accuracy checks of the fixed-step runs. Not for stateful digital controllers.

The solver is stepped here as ``solve_ivp`` steps it, with the same samples (its dense output
at the grid points ``k dt`` of the fixed-step run, from which the run statistics are summed and
every ``record.every``-th is logged), so that a run can stop: a state not finite or beyond
``bound`` at the end of a step marks the run ``diverged`` where it left the bound within that
step, and Ctrl-C keeps the samples computed so far (``interrupted``)."""

import time

import jax
import numpy as np
import scipy.integrate
from jax.flatten_util import ravel_pytree

from nnfbctl.engine import closed_loop, statistics
from nnfbctl.engine.simulate import Trajectory, step_count
from nnfbctl.kernel import interrupts


def flat_right_hand_side(plant, controller, reference):
    """``(f, y0, unravel)``: the closed loop on a flat state vector, compiled."""
    y0, unravel = ravel_pytree(closed_loop.initial_state(plant, controller))
    rhs = closed_loop.right_hand_side(plant, controller, reference)
    f = jax.jit(lambda t, y: ravel_pytree(rhs(t, unravel(y)))[0])
    return f, y0, unravel


def _healthy(y, bound):
    """Finite and within ``bound``: of a state, or per column of states."""
    return np.all(np.isfinite(y), axis=0) & np.all(np.abs(y) <= bound, axis=0)


def _solve(f, y0, t_eval, t_final, bound, rtol, atol, method):
    """``(t, y, status, t_diverged, nfev)`` with the samples at ``t_eval`` reached so far."""
    solver_class = getattr(scipy.integrate, method)
    solver = solver_class(lambda t, y: np.asarray(f(t, y)), 0.0, np.asarray(y0), float(t_final),
                          rtol=rtol, atol=atol)
    pieces, taken, status, t_diverged = [], 0, "ok", None
    try:
        while solver.status == "running":
            interrupts.raise_if_received()
            solver.step()
            if solver.status == "failed":  # the step size fell to round-off: a blow-up
                status, t_diverged = "diverged", float(solver.t)
                break
            reached = int(np.searchsorted(t_eval, solver.t, side="right"))
            if reached > taken:
                times = t_eval[taken:reached]
                pieces.append((times, solver.dense_output()(times)))
                taken = reached
            if not _healthy(solver.y, bound):
                status = "diverged"
                t_diverged = _crossing(solver.dense_output(), solver.t_old, solver.t, bound)
                break
    except KeyboardInterrupt:
        status = "interrupted"
    if not pieces:
        return np.zeros(0), np.zeros((len(y0), 0)), status, t_diverged, solver.nfev
    t = np.concatenate([times for times, _ in pieces])
    y = np.concatenate([states for _, states in pieces], axis=1)
    if t_diverged is not None:  # the samples before it
        keep = int(np.searchsorted(t, t_diverged, side="left"))
        t, y = t[:keep], y[:, :keep]
    return t, y, status, t_diverged, solver.nfev


def _crossing(dense, t_healthy, t_not, bound):
    """Where within a step the state leaves the bound: bisection on the step's interpolant
    to round-off."""
    while True:
        middle = 0.5 * (t_healthy + t_not)
        if middle in (t_healthy, t_not):
            return float(t_not)
        if _healthy(dense(middle), bound):
            t_healthy = middle
        else:
            t_not = middle


def simulate_adaptive(plant, controller, reference, *, t_final=10.0, dt=1e-3, every=10,
                      bound=1e6, rtol=1e-10, atol=1e-10, method="DOP853", final_window=5.0):
    """Solve to tolerance, sample at the fixed-step run's grid points (``k dt``) for the run
    statistics and keep every ``every``-th sample as the log, as a fixed-step run does."""
    n_steps = step_count(t_final, dt, every)
    grid = np.arange(n_steps + 1) * dt
    start = time.perf_counter()
    f, y0, unravel = flat_right_hand_side(plant, controller, reference)
    f(0.0, y0).block_until_ready()
    compile_seconds = time.perf_counter() - start
    start = time.perf_counter()
    t, y, status, t_diverged, nfev = _solve(f, y0, grid, t_final, bound, rtol, atol, method)
    simulate_seconds = time.perf_counter() - start
    sample = jax.jit(jax.vmap(lambda ti, yi: closed_loop.sample_signals(
        plant, controller, reference, ti, unravel(yi))))
    signals, roles, sums = {}, {}, None
    if len(t):
        nested = jax.device_get(sample(t, y.T))
        sums = statistics.from_samples(t, nested, t_final, final_window)
        if "regressor" in nested["controller"]:
            nested["diagnostic"]["regressor_gram"] = statistics.gram_before(
                nested["controller"]["regressor"])
        signals, roles = closed_loop.flatten(nested)
    logged = slice(None, None, every)
    return Trajectory(
        t=t[logged],
        signals={k: np.asarray(v)[logged] for k, v in signals.items()},
        roles=roles,
        status=status,
        t_diverged=t_diverged,
        compile_seconds=compile_seconds,
        simulate_seconds=simulate_seconds,
        info={"nfev": int(nfev), "dt": dt},
        statistics=sums,
    )
