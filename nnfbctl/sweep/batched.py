"""``hydra/launcher=batched``: a sweep whose members differ only in numbers is one vectorized
simulation.

1. Members of a sweep of up to ``large_sweep`` members are composed by Hydra as jobs: each gets
   Hydra's ``hydra.yaml`` and, once its folder is written, the job callbacks'
   ``on_job_start`` and ``on_job_end``. In a larger sweep, a member whose overrides only
   set values of existing keys is its base config (one per set of config-group choices,
   resolved once) with those values put in and the job's interpolations re-resolved: what
   Hydra's composition gives, at a fraction of the cost; any other member is composed by Hydra.
   A member refused by validation is recorded as failed.
2. Members are grouped by structure: the pytree definitions and leaf shapes of plant, controller
   and reference and the integration plan (integrator, dt, t_final, bound, every).
3. Each group is simulated with the members on the last axis (``vmap_last``) in equal chunks of
   at most ``chunk_size`` members (the last padded, so one executable serves the group): peak
   memory is that of one chunk.
4. Each member's run folder is written by the same code as a single run: ``.hydra/config.yaml``
   and ``overrides.yaml``, the sinks, ``metrics.json``; as soon as its chunk finishes, so that
   a killed sweep keeps what it finished. A member failing at any step is recorded as failed
   with its error, and the others go on.

Sweeps of more than ``large_sweep`` members write only ``metrics.json`` per member unless the
sweep sets ``record.sinks`` itself. A sweep of at least ``4 * chunk_size`` members per core is
shared between this process and ``workers - 1`` worker processes (default: one per CPU core),
each building, simulating and writing its share with its XLA pool on its own core.
"""

import contextlib
import ctypes
import functools
import logging
import os
import re
import signal
import sys
import threading
import time
from collections import defaultdict
from pathlib import Path

import jax
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import JobReturn, JobStatus, configure_log, filter_overrides, setup_globals
from hydra.plugins.launcher import Launcher
from omegaconf import DictConfig, ListConfig, OmegaConf, open_dict, read_write

from nnfbctl import interrupts
from nnfbctl.config.build import build, config_text, job_config
from nnfbctl.errors import require_integer
from nnfbctl.errors_cli import one_line
from nnfbctl.progress import progress_bar
from nnfbctl.record.metrics import write_metrics

log = logging.getLogger("nnfb")
MISSING = object()


class Member:
    def __init__(self, index, overrides):
        self.index = index
        self.overrides = list(overrides)
        self.config_yaml = ""
        self.choices = {}
        self.objective = None
        self.out_dir = None
        self.setup = None
        self.trajectory = None
        self.error = None
        self.base = None  # config-group choices of the base config, for a member of values
        self.values = {}
        self.hydra_yaml = None  # Hydra's hydra.yaml, for a member composed as a Hydra job
        self.job_config = None


NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
SIMPLE_KEY = re.compile(r"^[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)+$")


def _number(text):
    return int(text) if re.fullmatch(r"[+-]?\d+", text) else float(text)


@functools.lru_cache(maxsize=1024)
def _parsed(text):
    """Hydra's parse of one override (the same text recurs in every member of a sweep)."""
    return OverridesParser.create().parse_overrides([text])[0]


def value_overrides(overrides):
    """``(group_overrides, {key: value})`` when every non-group override sets an existing key's
    value, else ``None`` (the member is composed by Hydra in full). Plain ``key.path=number``
    overrides, the bulk of a gain sweep, are read directly; the rest by Hydra's parser."""
    groups, values, rest = [], {}, []
    for text in overrides:
        key, sep, value = text.partition("=")
        if sep and SIMPLE_KEY.match(key) and not key.startswith("hydra.") and NUMBER.match(value):
            values[key] = _number(value)
        else:
            rest.append(text)
    for text in rest:
        item = _parsed(text)
        key = item.key_or_group
        if item.is_add() or item.is_delete() or item.is_force_add() or item.package:
            return None
        if "." in key and not key.startswith("hydra.") and SIMPLE_KEY.match(key):
            values[key] = item.value()
        elif "." not in key and "/" not in key:
            groups.append(text)
        else:
            return None
    return groups, values


def validate_representatives(validate):
    """Wrap a sweeper's ``validate_batch_is_legal`` to compose one member per distinct set of
    config-group choices instead of every member: a 1000-member gain sweep would otherwise be
    composed twice. Members refused for their values are recorded as failed by the launchers
    and the sweep goes on."""

    def validate_batch_is_legal(self, batch):
        representatives = {}
        for overrides in batch:
            split = value_overrides(overrides)
            representatives.setdefault(tuple(split[0]) if split else tuple(overrides), overrides)
        return validate(self, list(representatives.values()))

    return validate_batch_is_legal


def raw_value(cfg, key):
    """The value at ``key`` as written (an interpolation stays one), or ``MISSING``."""
    parent_key, _, name = key.rpartition(".")
    parent = OmegaConf.select(cfg, parent_key) if parent_key else cfg
    if not isinstance(parent, DictConfig) or name not in parent:
        return MISSING
    node = parent._get_node(name)
    return node if isinstance(node, DictConfig | ListConfig) else node._value()


def structure_key(setup):
    components = (setup.plant, setup.controller, setup.reference)
    tree = jax.tree_util.tree_structure(components)
    shapes = tuple(getattr(x, "shape", ()) for x in jax.tree_util.tree_leaves(components))
    sim = setup.sim
    return (tree, shapes, sim["integrator"], sim["dt"], sim["t_final"], sim["bound"],
            setup.record["every"], setup.record["final_window"], setup.sampling)


class ResolvedBase:
    """A base config resolved once. A member that only sets values is that resolution with the
    values put in and every interpolation of the job re-resolved: what resolving the member's
    whole config gives, at the cost of a few lookups."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.job = job_config(cfg)
        raw = {}
        for key in self.job:
            node = cfg._get_node(key)
            if isinstance(node, DictConfig | ListConfig) and not node._is_interpolation():
                raw[key] = OmegaConf.to_container(node, resolve=False)
            else:
                raw[key] = node._value()
        self.interpolations = [path for path, value in _leaves(raw)
                               if isinstance(value, str | list) and "${" in str(value)]

    def member_job(self, values):
        cfg = self.cfg
        saved = {key: raw_value(cfg, key) for key in values}
        try:
            for key, value in values.items():
                if saved[key] is MISSING:
                    raise ValueError(f"{key}: no such key")
                OmegaConf.update(cfg, key, value, merge=False)
            job = _copy(self.job)
            for path in [*self.interpolations, *values]:
                value = OmegaConf.select(cfg, path)
                if isinstance(value, DictConfig | ListConfig):
                    value = OmegaConf.to_container(value, resolve=True)
                _put(job, path, value)
            return job
        finally:
            for key, value in saved.items():
                if value is not MISSING:
                    OmegaConf.update(cfg, key, value, merge=False)


def _leaves(node, prefix=""):
    if isinstance(node, dict) and node:
        for key, value in node.items():
            yield from _leaves(value, f"{prefix}.{key}" if prefix else str(key))
    else:
        yield prefix, node


def _copy(node):
    if isinstance(node, dict):
        return {k: _copy(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_copy(v) for v in node]
    return node


def _put(job, path, value):
    *parents, name = path.split(".")
    for key in parents:
        job = job[key]
    job[name] = value


def build_member(m, base, values, metrics_only):
    """Build and render a member from its :class:`ResolvedBase` and values."""
    if metrics_only:
        values = {**values, "record.sinks": ["metrics"]}
    job = base.member_job(values)
    m.config_yaml = config_text(job)
    m.objective = job.get("objective")
    m.setup = build(job, m.choices)


def simulate_group(group, chunk_size, progress=None, done=None):
    """Simulate members of one structure in this process: vectorized in chunks, or one by one
    with the adaptive integrator, calling ``done(members)`` as members finish (a chunk at a
    time). A member that cannot be simulated gets its error, and the others go on (see
    :func:`_isolate`). Returns ``False`` if interrupted (Ctrl-C, or ``progress`` raising
    ``KeyboardInterrupt``): members not started keep no trajectory."""
    from nnfbctl.engine.simulate import simulate_batch
    from nnfbctl.runner import run_simulation

    done = done or (lambda _members: None)
    sim, every = group[0].setup.sim, group[0].setup.record["every"]
    if sim["integrator"] == "dop853":
        for i, m in enumerate(group):
            try:
                m.trajectory = run_simulation(m.setup)
            except Exception as ex:  # noqa: BLE001 - the member is recorded as failed
                m.error = one_line(ex)
            done([m])
            if _interrupted(m):
                return False
            if progress is not None:
                progress(i + 1, len(group))
        return True

    def chunk_done(first, trajectories):
        part = group[first:first + len(trajectories)]
        for m, traj in zip(part, trajectories):
            m.trajectory = traj
        done(part)

    try:
        simulate_batch(
            [m.setup.plant for m in group], [m.setup.controller for m in group],
            [m.setup.reference for m in group], t_final=sim["t_final"], dt=sim["dt"],
            method=sim["integrator"], every=every, bound=sim["bound"], chunk_size=chunk_size,
            progress=progress, on_chunk=chunk_done,
            final_window=group[0].setup.record["final_window"], sampling=group[0].setup.sampling)
    except Exception as ex:  # noqa: BLE001 - a chunk failed: find the members that fail
        return _isolate(group, one_line(ex), chunk_size, progress, done)
    return not any(_interrupted(m) for m in group)


def _isolate(group, message, chunk_size, progress, done):
    """After the chunk of ``group`` that follows its finished members failed with ``message``:
    simulate that chunk's members one by one, each failing alone with its own error, then
    the rest of the group batched again. If every member of the chunk fails alone with the
    chunk's message, the error is the structure's (an integration plan that does not tile,
    a compile error) and the rest of the group is marked failed with it unsimulated."""
    from nnfbctl.engine.simulate import chunk_length

    rest = [m for m in group if m.trajectory is None and m.error is None]
    size = chunk_length(len(group), chunk_size)
    failing, later = rest[:size], rest[size:]
    if len(failing) == 1:
        failing[0].error = message
        done(failing)
    else:
        for m in failing:
            if not simulate_group([m], chunk_size, progress, done):
                return False
    if not later:
        return True
    if len(failing) > 1 and all(m.error == message for m in failing):
        for m in later:
            m.error = message
        done(later)
        return True
    return simulate_group(later, chunk_size, progress, done)


def overrides_text(overrides):
    """``overrides.yaml`` as Hydra writes it: a YAML list of the override strings."""
    import yaml

    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(list(overrides), Dumper=dumper, default_flow_style=False)


def finish_member(m):
    """Write the member's run folder; return ``(return value, warning or None)``. A member whose
    folder cannot be written is recorded as failed (in its ``metrics.json`` if that can be)."""
    try:
        return _write_member(m)
    except Exception as ex:  # noqa: BLE001 - the member is recorded as failed
        reason = f"its run folder could not be written: {_io_message(ex)}"
        m.error = f"{m.error}; {reason}" if m.error else reason
        with contextlib.suppress(Exception):
            write_metrics(m.out_dir / "metrics.json", {"status": "failed", "error": m.error})
        return _failed(m)


def _write_member(m):
    from nnfbctl.runner import write_outputs

    hydra_dir = m.out_dir / ".hydra"
    hydra_dir.mkdir(parents=True, exist_ok=True)
    (hydra_dir / "config.yaml").write_text(m.config_yaml)
    (hydra_dir / "overrides.yaml").write_text(overrides_text(m.overrides))
    if m.hydra_yaml is not None:
        (hydra_dir / "hydra.yaml").write_text(m.hydra_yaml)
    if m.error is None and m.trajectory is None:
        write_metrics(m.out_dir / "metrics.json", {"status": "interrupted", "t_end": 0.0})
        return {"status": "interrupted"}, None
    if m.error is not None:
        write_metrics(m.out_dir / "metrics.json", {"status": "failed", "error": m.error})
        return _failed(m)
    metrics = write_outputs(m.out_dir, m.trajectory, m.setup, m.config_yaml, m.choices)
    warning = None
    if metrics["status"] == "diverged":  # interrupted members are counted by the summary
        warning = (f"member #{m.index}: {metrics['status']} at t = "
                   f"{metrics.get('t_diverged', metrics['t_end'])} s")
    return (metrics.get(m.objective) if m.objective else metrics), warning


def _failed(m):
    return {"status": "failed"}, (f"member #{m.index} ({' '.join(filter_overrides(m.overrides))})"
                                  f" failed: {m.error}")


def _io_message(ex):
    return str(ex) if isinstance(ex, OSError) else one_line(ex)


def run_share(members, bases, metrics_only, chunk_size, progress=None, building=None):
    """Build, simulate and write a share of a sweep in this process. A member is either built
    already or names its base config (``m.base``) and values (``m.values``). Each member's
    folder is written as soon as it is known: a member refused at once, a chunk as it
    finishes, the members not run (after an interruption) at the end; a stop signal waits
    until the folders being written are complete. ``progress`` and ``building`` are called
    with the members simulated and built. Returns ``(return value, warning)`` per member and
    the number of structure groups."""
    resolved = {}
    groups = defaultdict(list)
    for i, m in enumerate(members):
        try:
            if m.setup is None and m.error is None:
                if m.base not in resolved:
                    resolved[m.base] = ResolvedBase(bases[m.base])
                build_member(m, resolved[m.base], m.values, metrics_only)
            if m.error is None:
                groups[structure_key(m.setup)].append(m)
        except Exception as ex:  # noqa: BLE001 - the member is recorded as failed
            m.error = one_line(ex)
        if building is not None:
            building(i + 1, len(members))
    outcomes = {}

    def write(finished):
        with interrupts.held():
            for m in finished:
                outcomes[m.index] = finish_member(m)

    done = 0
    try:
        write([m for m in members if m.error is not None])
        for group in groups.values():
            report = None if progress is None else (lambda d, _n, o=done: progress(o + d))
            if not simulate_group(group, chunk_size, report, write):
                break
            done += len(group)
    except KeyboardInterrupt:  # outside a simulation loop (compiling, writing): stop here
        pass
    with contextlib.suppress(KeyboardInterrupt):  # stopping already
        write([m for m in members if m.index not in outcomes])
    return [outcomes[m.index] for m in members], len(groups)


_stop = None  # in a worker: the main process's event asking it to stop (Ctrl-C there)
_terminated = False  # in a worker: SIGTERM came to it
PR_SET_PDEATHSIG = 1  # Linux prctl(2)


def _start_worker(core, stop, parent):
    global _stop
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the main process handles Ctrl-C
    signal.signal(signal.SIGTERM, _terminate)
    _die_with(parent)
    _stop = stop
    os.environ["NNFB_XLA_CORE"] = str(core)
    import nnfbctl  # noqa: F401  (starts the backend on that core)


def _terminate(_signum, _frame):
    """SIGTERM to a worker stops it as the main process's request does (at a segment's end)."""
    global _terminated
    _terminated = True


def _die_with(parent):
    """End this process when the process ``parent`` ends, however it ends: the kernel's
    parent-death signal on Linux, and a thread watching for a new parent (other systems, and a
    parent gone before the signal was set)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    threading.Thread(target=_watch_parent, args=(parent,), name="nnfb-parent-watch",
                     daemon=True).start()


def _watch_parent(parent, every=1.0):
    while os.getppid() == parent:
        time.sleep(every)
    os._exit(1)


def _stop_requested(_done):
    if _terminated or _stop.is_set():
        raise KeyboardInterrupt


def _worker_share(members, bases, metrics_only, chunk_size):
    from hydra.core.hydra_config import HydraConfig

    setup_globals()
    if bases:
        HydraConfig.instance().set_config(next(iter(bases.values())))
    return run_share(members, bases, metrics_only, chunk_size, _stop_requested)


class Worker:
    """A process with its XLA pool on its own core, started ahead of the work it will get."""

    def __init__(self, core, stop):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                                        initializer=_start_worker,
                                        initargs=(core, stop, os.getpid()))
        self.pool.submit(os.getpid)  # spawn now, while the main process prepares the sweep

    def run(self, members, bases, metrics_only, chunk_size):
        return self.pool.submit(_worker_share, members, bases, metrics_only, chunk_size)

    def close(self):
        self.pool.shutdown(cancel_futures=True)


def _share_result(future, stop):
    """A worker's results. Ctrl-C or SIGTERM while waiting asks every worker to stop (within a
    segment, having written what it finished) and the wait goes on."""
    while True:
        try:
            return future.result()
        except KeyboardInterrupt:
            stop.set()


def _stop_event():
    import multiprocessing

    return multiprocessing.get_context("spawn").Event()


def _interrupted(m):
    return m.error is None and (m.trajectory is None or m.trajectory.status == "interrupted")


def _other_cores(count):
    """Cores for ``count`` worker processes, avoiding the one this process computes on."""
    cores = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else [0]
    own = int(os.environ.get("NNFB_XLA_CORE", os.getpid())) % len(cores)
    return [(own + 1 + i) % len(cores) for i in range(count)]


# The main process starts on its share about a second before a spawned worker (measured on the
# 1000-member W2 sweep: 1.1 s of ~12 s), so it takes that much more work.
MAIN_SHARE_WEIGHT = 1.1


def share_bounds(count, workers):
    """Split ``count`` members into the main process's share and ``workers`` equal shares."""
    weights = [MAIN_SHARE_WEIGHT] + [1.0] * workers
    edges, total = [0.0], sum(weights)
    for w in weights:
        edges.append(edges[-1] + w * count / total)
    return [round(e) for e in edges]


class BatchedSweep(Launcher):
    def __init__(self, chunk_size=64, large_sweep=50, workers=None, max_members=10_000):
        for key, value, minimum in (("chunk_size", chunk_size, 1), ("large_sweep", large_sweep, 0),
                                    ("workers", workers or 0, 0), ("max_members", max_members, 1)):
            require_integer(f"hydra.launcher.{key}", value, minimum)
        self.chunk_size = chunk_size
        self.large_sweep = large_sweep
        self.workers = workers or len(os.sched_getaffinity(0))
        self.max_members = max_members
        self.config = self.hydra_context = self.task_function = None
        self._bases = {}
        self._choices = {}
        self._sweep_dirs = {}  # id(config) -> (config, its sweep folder when subdir is the default)

    def setup(self, *, hydra_context, task_function, config):
        self.config, self.hydra_context, self.task_function = config, hydra_context, task_function

    def _base(self, groups):
        key = tuple(groups)
        if key not in self._bases:
            cfg = self.hydra_context.config_loader.load_sweep_config(self.config, list(groups))
            self._bases[key], self._choices[id(cfg)] = cfg, _choices(cfg)
        return self._bases[key]

    def launch(self, job_overrides, initial_job_idx):
        setup_globals()
        configure_log(self.config.hydra.hydra_logging, self.config.hydra.verbose)
        Path(str(self.config.hydra.sweep.dir)).mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        members = [Member(initial_job_idx + i, o) for i, o in enumerate(job_overrides)]
        explicit_sinks = any(o.split("=")[0].lstrip("+") == "record.sinks"
                             for o in job_overrides[0]) if job_overrides else False
        metrics_only = len(members) > self.large_sweep and not explicit_sinks
        n_workers = min(self.workers, len(members) // (4 * self.chunk_size)) - 1
        stop = _stop_event() if n_workers > 0 else None
        workers = [Worker(core, stop) for core in _other_cores(n_workers)]
        try:
            as_jobs = len(members) <= self.large_sweep
            composing = progress_bar("composing", unit="member")
            for i, m in enumerate(members):
                self._prepare(m, metrics_only, as_jobs)
                if composing is not None:
                    composing(i + 1, len(members))
            shared = [m for m in members if m.base is not None]
            log.info("sweep of %d members, simulated in chunks of up to %d%s%s", len(members),
                     self.chunk_size, f" by {len(workers) + 1} processes" if workers else "",
                     " (metrics only: a large sweep)" if metrics_only else "")
            bounds = share_bounds(len(shared), len(workers))
            own = [m for m in members if m.base is None] + shared[:bounds[1]]
            futures = [worker.run(shared[lo:hi], self._bases, metrics_only, self.chunk_size)
                       for worker, lo, hi in zip(workers, bounds[1:], bounds[2:])]
            bar = progress_bar("sweep", unit="member")
            results, simulations = run_share(
                own, self._bases, metrics_only, self.chunk_size,
                None if bar is None else (lambda done: bar(done, len(members))),
                progress_bar("building", unit="member"))
            outcomes = dict(zip((m.index for m in own), results))
            if stop is not None and (interrupts.received() or any(map(_interrupted, own))):
                stop.set()
            for future, lo, hi in zip(futures, bounds[1:], bounds[2:]):
                part = shared[lo:hi]
                try:
                    results, groups = _share_result(future, stop)
                    simulations += groups
                except Exception as ex:  # noqa: BLE001 - the share is recorded as failed
                    results = [({"status": "failed"}, f"member #{m.index} failed: worker "
                                f"process: {one_line(ex)}") for m in part]
                outcomes.update(zip((m.index for m in part), results))
                if bar is not None:
                    bar(len(outcomes), len(members))
        finally:
            if stop is not None:  # a worker still running (this process failed) stops
                stop.set()
            for worker in workers:
                worker.close()
        results = []
        for m in members:
            value, warning = outcomes[m.index]
            if warning:
                (log.error if m.error or value == {"status": "failed"} else log.warning)(warning)
            ret = JobReturn(overrides=m.overrides, working_dir=str(m.out_dir), task_name="nnfb",
                            status=JobStatus.COMPLETED)
            ret.return_value = value
            if m.job_config is not None:
                self._job_callbacks(m, ret)
            results.append(ret)
        log.info("%d members done in %.1f s (%d vectorized simulation%s)", len(members),
                 time.perf_counter() - start, simulations, "" if simulations == 1 else "s")
        return results

    def _fast_path_allowed(self):
        """A member folder named after the overrides needs Hydra's own composition."""
        sweep = OmegaConf.to_container(self.config.hydra.sweep, resolve=False)
        return "override_dirname" not in str(sweep.get("subdir", ""))

    def _prepare(self, m, metrics_only, as_job):
        """Compose a member in full and build it, or (a member that sets only values) name its
        base config and values, to be built where it is simulated. A member composed ``as_job``
        also gets Hydra's ``hydra.yaml`` and, at the end, the job callbacks."""
        split = None if as_job or not self._fast_path_allowed() else value_overrides(m.overrides)
        try:
            if split is None:
                cfg = self.hydra_context.config_loader.load_sweep_config(self.config, m.overrides)
                with open_dict(cfg):
                    cfg.hydra.job.num = cfg.hydra.job.id = m.index
                m.out_dir, m.choices = self._out_dir(cfg, m.index), _choices(cfg)
                self._sweep_dirs.pop(id(cfg), None)
                if as_job:
                    self._start_job(m, cfg)
                build_member(m, ResolvedBase(cfg), {}, metrics_only)
            else:
                cfg = self._base(split[0])
                m.out_dir, m.choices = self._out_dir(cfg, m.index), self._choices[id(cfg)]
                m.base, m.values = tuple(split[0]), split[1]
        except Exception as ex:  # noqa: BLE001 - the member is recorded as failed
            m.error, m.base = one_line(ex), None
        if m.out_dir is None:
            m.out_dir = self._out_dir(self.config, m.index)

    def _start_job(self, m, cfg):
        """What Hydra's own launchers do for a job before running it."""
        with read_write(cfg.hydra.runtime), open_dict(cfg.hydra.runtime):
            cfg.hydra.runtime.output_dir = os.path.abspath(m.out_dir)
        m.job_config = cfg
        m.hydra_yaml = OmegaConf.to_yaml(OmegaConf.masked_copy(cfg, "hydra"))

    def _job_callbacks(self, m, ret):
        """``on_job_start`` and ``on_job_end`` of the job callbacks, one member after another
        once the members are simulated together (a callback may keep state from the start of
        a job to its end, as Hydra's own ``PickleJobInfoCallback`` does)."""
        cfg = m.job_config
        task = OmegaConf.masked_copy(cfg, [k for k in cfg if k != "hydra"])
        ret.cfg, ret.hydra_cfg = task, OmegaConf.masked_copy(cfg, "hydra")
        callbacks = self.hydra_context.callbacks
        with _hydra_config(cfg):
            callbacks.on_job_start(config=cfg, task_function=self.task_function)
            callbacks.on_job_end(config=cfg, job_return=ret)

    def _out_dir(self, cfg, index):
        key = id(cfg)
        if key not in self._sweep_dirs:
            sweep = cfg.hydra.sweep
            default = sweep._get_node("subdir")._value() == "${hydra.job.num}"  # Hydra's default
            self._sweep_dirs[key] = (cfg, Path(str(sweep.dir)) if default else None)
        sweep_dir = self._sweep_dirs[key][1]
        if sweep_dir is not None:
            return sweep_dir / str(index)
        with open_dict(cfg):
            cfg.hydra.job.num = index
            cfg.hydra.job.id = index
        return Path(str(cfg.hydra.sweep.dir)) / str(cfg.hydra.sweep.subdir)


@contextlib.contextmanager
def _hydra_config(cfg):
    from hydra.core.hydra_config import HydraConfig

    saved = HydraConfig.instance().cfg
    HydraConfig.instance().set_config(cfg)
    try:
        yield
    finally:
        HydraConfig.instance().cfg = saved


def _choices(cfg):
    return {k: v for k, v in cfg.hydra.runtime.choices.items() if not k.startswith("hydra")}
