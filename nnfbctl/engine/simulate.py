"""Fixed-step simulation of the closed loop with ``lax.scan``, one compiled function per structure.

The run is ``n_steps = t_final / dt`` integrator steps, logged every ``every`` steps (at the start
of each block of steps, never from inside solver stages). Blocks are grouped into segments: each
segment is one call of the compiled scan, so a long run reports progress and an interrupted run
keeps the segments it finished. After every block the state is checked; the first non-finite
value, or one beyond ``bound``, freezes the trajectory there and marks the run ``diverged``.

``simulate_batch`` runs the same per-trajectory functions mapped over components whose leaves
carry a trailing batch axis (:mod:`nnfbctl.engine.batch_last`): a sweep whose members differ
only in numbers is one compiled call.
"""

import math
import time
from dataclasses import dataclass, field
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from nnfbctl.engine import closed_loop
from nnfbctl.engine.batch_last import vmap_last
from nnfbctl.engine.integrators import STEPPERS
from nnfbctl.errors import ConfigError, show

MAX_SEGMENT_BLOCKS = 256


@dataclass
class Trajectory:
    """Logged signals of one run: ``signals[name]`` has shape (samples,) or (samples, k)."""

    t: np.ndarray
    signals: dict
    status: str = "ok"
    t_diverged: float | None = None
    compile_seconds: float = 0.0
    simulate_seconds: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def n_samples(self):
        return len(self.t)

    def columns(self):
        """Flat column dict: ``t``, then ``name`` for scalars and ``name_1..name_k`` for vectors."""
        cols = {"t": self.t}
        for name, value in self.signals.items():
            if value.ndim == 1:
                cols[name] = value
            else:
                for i in range(value.shape[1]):
                    cols[f"{name}_{i + 1}"] = value[:, i]
        return cols

    def __getitem__(self, name):
        return self.signals[name]


MAX_STEPS = 2**53  # the step counter k gives the time k dt exactly up to here


def step_count(t_final, dt, every):
    """Number of integrator steps, checked to tile ``t_final`` with whole logging blocks."""
    ratio = t_final / dt
    if not ratio < MAX_STEPS:
        raise ConfigError("sim.dt", f"t_final / dt = {ratio:.3g} integrator steps; at most "
                          f"2^53 (about {MAX_STEPS:.2g}) are possible")
    n_steps = round(ratio)
    if n_steps < 1 or abs(n_steps * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ConfigError("sim.t_final", f"must be a whole multiple of sim.dt = {show(dt)}, "
                          f"got {show(t_final)}")
    if n_steps % every:
        raise ConfigError("record.every", f"must divide the number of integrator steps "
                          f"t_final / dt = {show(n_steps)}, got {show(every)}")
    return n_steps


def _segment(components, carry, dt, bound, *, blocks, every, method, batch=None):
    """``blocks`` logging blocks of ``every`` steps from ``carry``. ``batch`` is ``None`` for
    one run, else ``(axes, members)``: the batch axes of ``components`` (``None`` or ``-1``)
    and their count; the per-trajectory pieces are then mapped with the members last, and the
    step counter ``k`` stays one scalar shared by all."""
    step = STEPPERS[method]

    def advance(components, t, y, dt):
        plant, controller, reference = components
        rhs = closed_loop.right_hand_side(plant, controller, reference)
        x, z = step(rhs, t, y, dt)
        after_step = getattr(controller, "after_step", None)
        return x, z if after_step is None else after_step(z)

    def signals(components, t, y):
        return closed_loop.sample_signals(*components, t, y)

    healthy = closed_loop.is_healthy
    if batch is not None:
        axes, members = batch
        advance = vmap_last(advance, (axes, None, -1, None), members)
        signals = vmap_last(signals, (axes, None, -1), members)
        healthy = vmap_last(healthy, (-1, None), members)

    def inner(c, _):
        k, y = c
        return (k + 1, advance(components, k * dt, y, dt)), None

    def block(c, _):
        k, y, alive, k_dead = c
        logged = signals(components, k * dt, y)
        (k_next, y_next), _ = jax.lax.scan(inner, (k, y), None, length=every)
        still_alive = alive & healthy(y_next, bound)
        y_kept = jax.tree_util.tree_map(lambda a, b: jnp.where(still_alive, a, b), y_next, y)
        k_dead = jnp.where(alive & ~still_alive, k_next, k_dead)
        return (k_next, y_kept, still_alive, k_dead), (logged, alive)

    return jax.lax.scan(block, carry, None, length=blocks)


def _initial_carry(components, batch=None):
    def initial(components):
        plant, controller, _ = components
        return closed_loop.initial_state(plant, controller)

    if batch is None:
        y0, flags = initial(components), ()
    else:
        axes, members = batch
        y0, flags = vmap_last(initial, (axes,), members)(components), (members,)
    return (jnp.asarray(0, jnp.int64), y0, jnp.ones(flags, bool), jnp.full(flags, -1, jnp.int64))


_compiled = {}


def _compile(kind, fn, *args):
    """Compile ``fn`` for the structure and shapes of ``args`` once per process (and through the
    persistent cache once per machine); return the executable and the seconds it took."""
    leaves, treedef = jax.tree_util.tree_flatten(args)
    key = (kind, treedef, tuple((np.shape(x), str(getattr(x, "dtype", type(x)))) for x in leaves))
    if key in _compiled:
        return _compiled[key], 0.0
    start = time.perf_counter()
    compiled = jax.jit(fn).lower(*args).compile()
    _compiled[key] = compiled
    return compiled, time.perf_counter() - start


def _plan(t_final, dt, every):
    n_steps = step_count(t_final, dt, every)
    n_samples = n_steps // every + 1
    n_segments = math.ceil(n_samples / MAX_SEGMENT_BLOCKS)
    blocks = math.ceil(n_samples / n_segments)
    return n_steps, n_samples, n_segments, blocks


def _run(components, *, t_final, dt, method, every, bound, batched, progress):
    """``batched`` is ``False`` for one run, else ``(axes, members)``: the pytree of batch axes
    of ``components`` and the batch size."""
    if method not in STEPPERS:
        raise ValueError(f"sim.integrator={method!r}: allowed {sorted(STEPPERS)}")
    n_steps, n_samples, n_segments, blocks = _plan(t_final, dt, every)
    batch = None if batched is False else batched
    segment = partial(_segment, blocks=blocks, every=every, method=method, batch=batch)
    init = partial(_initial_carry, batch=batch)
    dt_arr, bound_arr = jnp.asarray(dt, float), jnp.asarray(bound, float)
    axes_key = str(batched) if batched is not False else False
    initial, _ = _compile(("init", axes_key), init, components)
    carry = initial(components)
    compiled, compile_seconds = _compile(
        ("segment", axes_key, blocks, every, method), segment, components, carry, dt_arr,
        bound_arr)
    pieces, status = [], "ok"
    start = time.perf_counter()
    try:
        for i in range(n_segments):
            carry, out = compiled(components, carry, dt_arr, bound_arr)
            pieces.append(jax.device_get(out))
            if progress is not None:
                progress(i + 1, n_segments)
    except KeyboardInterrupt:
        status = "interrupted"
    jax.block_until_ready(carry)
    simulate_seconds = time.perf_counter() - start
    members_first = (lambda a: a) if batched is False else (lambda a: np.moveaxis(a, -1, 0))
    if pieces:
        signals = {name: members_first(np.concatenate([p[0][name] for p in pieces]))
                   for name in pieces[0][0]}
        alive = members_first(np.concatenate([p[1] for p in pieces]))
    else:
        signals = {}
        alive = np.zeros((0,) if batched is False else (batched[1], 0), bool)
    k_dead = np.asarray(carry[3])
    k_dead = np.where((k_dead >= 0) & (k_dead <= n_steps), k_dead, -1)
    return dict(
        signals=signals,
        alive=alive,
        k_dead=k_dead,
        n_samples=n_samples,
        status=status,
        every=every,
        dt=dt,
        compile_seconds=compile_seconds,
        simulate_seconds=simulate_seconds,
    )


def _trajectory(raw, signals, alive, k_dead):
    n = min(raw["n_samples"], alive.shape[0])
    status = raw["status"]
    valid = n
    t_diverged = None
    if k_dead >= 0:
        status = "diverged"
        t_diverged = float(k_dead * raw["dt"])
        valid = int(np.argmin(alive[:n])) if not alive[:n].all() else n
    t = np.arange(valid) * raw["every"] * raw["dt"]
    return Trajectory(
        t=t,
        signals={k: np.asarray(v[:valid]) for k, v in signals.items()},
        status=status,
        t_diverged=t_diverged,
        compile_seconds=raw["compile_seconds"],
        simulate_seconds=raw["simulate_seconds"],
    )


def simulate(plant, controller, reference, *, t_final=10.0, dt=1e-3, method="rk4", every=10,
             bound=1e6, progress=None):
    """Simulate one closed-loop run; see the module docstring."""
    raw = _run((plant, controller, reference), t_final=t_final, dt=dt, method=method,
               every=every, bound=bound, batched=False, progress=progress)
    return _trajectory(raw, raw["signals"], raw["alive"], int(raw["k_dead"]))


def stack_components(items):
    """Stack equal-structure pytrees into one with a trailing batch axis, except leaves equal in
    every member, which stay single (batch axis ``None``): the shared reference or plant of a
    gain sweep is then computed once per step, not once per member. Returns
    ``(stacked, axes)``, ``axes`` the pytree of batch axes (``-1`` or ``None``) for
    :func:`~nnfbctl.engine.batch_last.vmap_last`."""
    structures = {jax.tree_util.tree_structure(item) for item in items}
    if len(structures) != 1:
        raise ValueError("members differ in structure and cannot be batched together")

    def axis(*xs):
        first = np.asarray(xs[0])
        return None if all(np.array_equal(first, np.asarray(x)) for x in xs[1:]) else -1

    def stack(ax, *xs):
        return jnp.asarray(xs[0]) if ax is None else jnp.stack([jnp.asarray(x) for x in xs], -1)

    axes = jax.tree_util.tree_map(axis, *items)
    stacked = jax.tree_util.tree_map(stack, axes, *items, is_leaf=lambda x: x is None)
    return stacked, axes


def simulate_batch(plants, controllers, references, *, t_final=10.0, dt=1e-3, method="rk4",
                   every=10, bound=1e6, progress=None, chunk_size=None):
    """Simulate several runs of one structure as vmapped calls of at most ``chunk_size``
    members (all at once by default; the chunks are made equal and the last one padded, so
    that one executable serves every chunk);
    returns a list of :class:`Trajectory`, one per member, each equal to the run alone to
    round-off. ``progress(members_done, members)`` is called as segments finish. After an
    interruption (Ctrl-C) the chunks not started are skipped: the list is then shorter."""
    members = list(zip(plants, controllers, references))
    chunk = len(members)
    if chunk_size and chunk_size < len(members):  # equal chunks of at most chunk_size
        chunk = math.ceil(len(members) / math.ceil(len(members) / int(chunk_size)))
    out = []
    for first in range(0, len(members), chunk):
        part = members[first:first + chunk]
        padded = part + [part[-1]] * (chunk - len(part))
        stacked = [stack_components(list(c)) for c in zip(*padded)]
        components = tuple(c for c, _ in stacked)
        axes = tuple(a for _, a in stacked)
        report = None
        if progress is not None:
            size = len(part)

            def report(done, total, first=first, size=size):
                progress(first + size * done / total, len(members))
        raw = _run(components, t_final=t_final, dt=dt, method=method, every=every, bound=bound,
                   batched=(axes, chunk), progress=report)
        for i in range(len(part)):
            signals = {k: v[i] for k, v in raw["signals"].items()}
            out.append(_trajectory(raw, signals, raw["alive"][i], int(raw["k_dead"][i])))
        if raw["status"] == "interrupted":
            break
    return out


def logged_signals(components, *, t_final, dt, method="rk4", every=10, bound=1e6):
    """The logged signals of one run as a pure, differentiable function of its components
    (one scan over the whole run; for gradients through the closed loop)."""
    n_steps = step_count(t_final, dt, every)
    blocks = n_steps // every + 1
    _, (signals, _) = _segment(components, _initial_carry(components), jnp.asarray(dt, float),
                               jnp.asarray(bound, float), blocks=blocks, every=every,
                               method=method)
    return jnp.arange(blocks) * every * dt, signals
