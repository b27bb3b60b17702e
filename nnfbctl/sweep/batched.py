"""``hydra/launcher=batched``: a sweep whose members differ only in numbers is one vmapped
simulation.

1. Every member's config is composed and built. A member whose overrides only set values of
   existing keys is the base config of its config-group choices with those values put in (what
   Hydra's composition gives, at a fraction of the cost: the values are set on the shared base,
   the member is built and its resolved config kept as text, and the base is restored); any other
   member is composed by Hydra in full. A member refused by validation is recorded as failed.
2. Members are grouped by structure: the pytree definitions and leaf shapes of plant, controller
   and reference and the integration plan (integrator, dt, t_final, bound, every).
3. Each group is simulated with ``vmap`` in chunks of ``chunk_size`` members (the last chunk
   padded, so one executable serves the group): peak memory is that of one chunk.
4. Each member's run folder is written by the same code as a single run: ``.hydra/config.yaml``
   and ``overrides.yaml``, the sinks, ``metrics.json`` (Hydra's per-job ``hydra.yaml`` and job
   callbacks are not written or called).

Sweeps of more than ``large_sweep`` members write only ``metrics.json`` per member unless the
sweep sets ``record.sinks`` itself. A group of at least ``2 * chunk_size`` members is split
over ``workers`` processes (default: one per CPU core), each with its XLA pool on its own core.
"""

import logging
import os
import re
import time
from collections import defaultdict
from pathlib import Path

import jax
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import JobReturn, JobStatus, configure_log, filter_overrides, setup_globals
from hydra.plugins.launcher import Launcher
from omegaconf import DictConfig, ListConfig, OmegaConf, open_dict

from nnfbctl.config.build import build, config_text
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


NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
SIMPLE_KEY = re.compile(r"^[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)+$")


def _number(text):
    return int(text) if re.fullmatch(r"[+-]?\d+", text) else float(text)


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
    parsed = OverridesParser.create().parse_overrides(rest) if rest else []
    for item, text in zip(parsed, rest):
        key = item.key_or_group
        if item.is_add() or item.is_delete() or item.is_force_add() or item.package:
            return None
        if "." in key and not key.startswith("hydra."):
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
            setup.record["every"])


def _start_worker(core):
    os.environ["NNFB_XLA_CORE"] = str(core)
    import nnfbctl  # noqa: F401  (starts the backend on that core)


def _simulate_part(plants, controllers, references, options):
    from nnfbctl.engine.simulate import simulate_batch

    return simulate_batch(plants, controllers, references, **options)


class Workers:
    """One single-process pool per core."""

    def __init__(self, count):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        context = multiprocessing.get_context("spawn")
        self.pools = [ProcessPoolExecutor(1, mp_context=context, initializer=_start_worker,
                                          initargs=(core,)) for core in range(count)]

    def simulate(self, group, options, progress=None):
        """Split a group into contiguous parts, one per worker."""
        bounds = [round(i * len(group) / len(self.pools)) for i in range(len(self.pools) + 1)]
        futures = []
        for pool, lo, hi in zip(self.pools, bounds, bounds[1:]):
            part = group[lo:hi]
            futures.append(pool.submit(
                _simulate_part, [m.setup.plant for m in part],
                [m.setup.controller for m in part], [m.setup.reference for m in part], options))
        out = []
        for future, hi in zip(futures, bounds[1:]):
            out.extend(future.result())
            if progress is not None:
                progress(hi, len(group))
        return out

    def close(self):
        for pool in self.pools:
            pool.shutdown()


class BatchedSweep(Launcher):
    def __init__(self, chunk_size=256, large_sweep=50, workers=None):
        self.chunk_size = int(chunk_size)
        self.large_sweep = int(large_sweep)
        self.workers = int(workers) if workers else len(os.sched_getaffinity(0))
        self.config = self.hydra_context = self.task_function = None
        self._bases = {}

    def setup(self, *, hydra_context, task_function, config):
        self.config, self.hydra_context, self.task_function = config, hydra_context, task_function

    def _base(self, groups):
        key = tuple(groups)
        if key not in self._bases:
            self._bases[key] = self.hydra_context.config_loader.load_sweep_config(
                self.config, list(groups))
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
        for m in members:
            self._prepare(m, metrics_only)
        groups = defaultdict(list)
        for m in members:
            if m.error is None:
                groups[structure_key(m.setup)].append(m)
        log.info("Launching %d jobs as %d batched simulation(s)%s", len(members), len(groups),
                 " (metrics only: a large sweep)" if metrics_only else "")
        bar, done = progress_bar("sweep", unit="member"), 0
        for group in groups.values():
            offset = done
            self._simulate(group, None if bar is None else
                           lambda d, _n, o=offset: bar(o + d, len(members)))
            done += len(group)
        results = [self._finish(m) for m in members]
        log.info("%d members in %.1f s", len(members), time.perf_counter() - start)
        return results

    def _fast_path_allowed(self):
        """A member folder named after the overrides needs Hydra's own composition."""
        sweep = OmegaConf.to_container(self.config.hydra.sweep, resolve=False)
        return "override_dirname" not in str(sweep.get("subdir", ""))

    def _prepare(self, m, metrics_only):
        split = value_overrides(m.overrides) if self._fast_path_allowed() else None
        try:
            if split is None:
                cfg = self.hydra_context.config_loader.load_sweep_config(self.config, m.overrides)
                self._build_member(m, cfg, {}, metrics_only)
            else:
                self._build_member(m, self._base(split[0]), split[1], metrics_only)
        except Exception as ex:  # noqa: BLE001 - the member is recorded as failed
            m.error = one_line(ex)
        if m.out_dir is None:
            m.out_dir = self._out_dir(self.config, m.index)

    def _out_dir(self, cfg, index):
        sweep = cfg.hydra.sweep
        if sweep._get_node("subdir")._value() == "${hydra.job.num}":  # Hydra's default
            return Path(str(sweep.dir)) / str(index)
        with open_dict(cfg):
            cfg.hydra.job.num = index
            cfg.hydra.job.id = index
        return Path(str(cfg.hydra.sweep.dir)) / str(cfg.hydra.sweep.subdir)

    def _build_member(self, m, cfg, values, metrics_only):
        """Set ``values`` on ``cfg``, build and render the member, then restore ``cfg``."""
        m.out_dir = self._out_dir(cfg, m.index)
        m.choices = {k: v for k, v in cfg.hydra.runtime.choices.items()
                     if not k.startswith("hydra")}
        if metrics_only:
            values = {**values, "record.sinks": ["metrics"]}
        saved = {key: raw_value(cfg, key) for key in values}
        try:
            for key, value in values.items():
                if saved[key] is MISSING:
                    raise ValueError(f"{key}: no such key")
                OmegaConf.update(cfg, key, value, merge=False)
            m.config_yaml = config_text(cfg)
            m.objective = cfg.get("objective")
            m.setup = build(cfg)
        finally:
            for key, value in saved.items():
                if value is not MISSING:
                    OmegaConf.update(cfg, key, value, merge=False)

    def _simulate(self, group, progress=None):
        from nnfbctl.engine.simulate import simulate_batch
        from nnfbctl.runner import run_simulation

        sim, every = group[0].setup.sim, group[0].setup.record["every"]
        if sim["integrator"] == "dop853":
            for m in group:
                m.trajectory = run_simulation(m.setup)
            return
        options = dict(t_final=sim["t_final"], dt=sim["dt"], method=sim["integrator"],
                       every=every, bound=sim["bound"], chunk_size=self.chunk_size)
        workers = min(self.workers, len(group) // self.chunk_size)
        if workers > 1:
            log.info("simulating %d members in %d worker processes", len(group), workers)
            pool = Workers(workers)
            try:
                trajectories = pool.simulate(group, options, progress)
            finally:
                pool.close()
        else:
            trajectories = simulate_batch(
                [m.setup.plant for m in group], [m.setup.controller for m in group],
                [m.setup.reference for m in group], progress=progress, **options)
        for m, traj in zip(group, trajectories):
            m.trajectory = traj

    def _finish(self, m):
        from nnfbctl.runner import write_outputs

        hydra_dir = m.out_dir / ".hydra"
        hydra_dir.mkdir(parents=True, exist_ok=True)
        (hydra_dir / "config.yaml").write_text(m.config_yaml)
        OmegaConf.save(OmegaConf.create(m.overrides), hydra_dir / "overrides.yaml")
        ret = JobReturn(overrides=m.overrides, working_dir=str(m.out_dir), task_name="nnfb",
                        status=JobStatus.COMPLETED)
        if m.error is not None:
            log.error("member #%d (%s) failed: %s", m.index,
                      " ".join(filter_overrides(m.overrides)), m.error)
            write_metrics(m.out_dir / "metrics.json", {"status": "failed", "error": m.error})
            ret.return_value = {"status": "failed"}
            return ret
        metrics = write_outputs(m.out_dir, m.trajectory, m.setup, m.config_yaml, m.choices)
        if metrics["status"] != "ok":
            log.warning("member #%d: %s at t = %s s", m.index, metrics["status"],
                        metrics.get("t_diverged", metrics["t_end"]))
        ret.return_value = metrics.get(m.objective) if m.objective else metrics
        return ret
