"""``hydra/launcher=batched``: a sweep whose members differ only in numbers is one vmapped
simulation.

1. Every member's config is composed (a member whose overrides only set values of existing keys
   is the base config of its config-group choices with those values put in, which is what
   Hydra's composition gives, at a fraction of the cost) and built; a member refused by
   validation is recorded as failed.
2. Members are grouped by structure: the pytree definitions of plant, controller and reference
   (classes, shapes, static fields) and the integration plan (integrator, dt, t_final, every).
3. Each group is simulated with ``vmap`` in chunks of ``chunk_size`` members (the last chunk
   padded, so one executable serves the group): peak memory is that of one chunk.
4. Each member's run folder is written by the same code as a single run (``.hydra/`` with its
   config and overrides, the sinks, ``metrics.json``).

Sweeps of more than ``large_sweep`` members write only ``metrics.json`` per member unless the
sweep sets ``record.sinks`` itself.
"""

import copy
import logging
import time
from collections import defaultdict
from pathlib import Path

import jax
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import JobReturn, JobStatus, configure_log, filter_overrides, setup_globals
from hydra.plugins.launcher import Launcher
from omegaconf import OmegaConf, open_dict

from nnfbctl.config.build import build
from nnfbctl.errors_cli import one_line
from nnfbctl.progress import progress_bar
from nnfbctl.record.metrics import write_metrics

log = logging.getLogger("nnfb")


class Member:
    def __init__(self, index, overrides):
        self.index = index
        self.overrides = list(overrides)
        self.config = None
        self.setup = None
        self.trajectory = None
        self.error = None

    @property
    def out_dir(self):
        return Path(str(self.config.hydra.sweep.dir)) / str(self.config.hydra.sweep.subdir)


def value_overrides(overrides):
    """``(group_overrides, {key: value})`` when every non-group override sets an existing key's
    value, else ``None`` (the member is composed by Hydra in full)."""
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    groups, values = [], {}
    for item, text in zip(parsed, overrides):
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


def structure_key(member):
    s, rec = member.setup, member.setup.sim
    tree = jax.tree_util.tree_structure((s.plant, s.controller, s.reference))
    leaves = jax.tree_util.tree_leaves((s.plant, s.controller, s.reference))
    shapes = tuple(getattr(x, "shape", ()) for x in leaves)
    return (tree, shapes, rec["integrator"], rec["dt"], rec["t_final"], rec["bound"],
            s.record["every"])


class BatchedSweep(Launcher):
    def __init__(self, chunk_size=256, large_sweep=50):
        self.chunk_size = int(chunk_size)
        self.large_sweep = int(large_sweep)
        self.config = self.hydra_context = self.task_function = None
        self._bases = {}

    def setup(self, *, hydra_context, task_function, config):
        self.config, self.hydra_context, self.task_function = config, hydra_context, task_function

    def compose(self, overrides):
        split = value_overrides(overrides)
        loader = self.hydra_context.config_loader
        if split is None:
            return loader.load_sweep_config(self.config, list(overrides))
        groups, values = split
        key = tuple(groups)
        if key not in self._bases:
            self._bases[key] = loader.load_sweep_config(self.config, groups)
        cfg = copy.deepcopy(self._bases[key])
        for name, value in values.items():
            OmegaConf.update(cfg, name, value, merge=False)
        with open_dict(cfg):
            cfg.hydra.overrides.task = list(overrides)
        return cfg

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
                groups[structure_key(m)].append(m)
        log.info("Launching %d jobs as %d batched simulation(s)%s", len(members), len(groups),
                 " (metrics only: a large sweep)" if metrics_only else "")
        done = [0]
        bar = progress_bar("sweep", enabled=True)
        for group in groups.values():
            self._simulate(group)
            done[0] += len(group)
            if bar:
                bar(done[0], len(members))
        results = [self._finish(m) for m in members]
        log.info("%d members in %.1f s", len(members), time.perf_counter() - start)
        return results

    def _prepare(self, m, metrics_only):
        try:
            m.config = self.compose(m.overrides)
            with open_dict(m.config):
                m.config.hydra.job.id = m.index
                m.config.hydra.job.num = m.index
                if metrics_only:
                    m.config.record.sinks = ["metrics"]
            m.setup = build(self.job_config(m))
        except Exception as ex:  # noqa: BLE001 - the member is recorded as failed
            m.error = one_line(ex)
            if m.config is None:
                m.config = self.compose_fallback(m)

    def compose_fallback(self, m):
        cfg = copy.deepcopy(self.config)
        with open_dict(cfg):
            cfg.hydra.job.num = m.index
            cfg.hydra.overrides.task = m.overrides
        return cfg

    @staticmethod
    def job_config(m):
        cfg = copy.deepcopy(m.config)
        with open_dict(cfg):
            del cfg["hydra"]
        return cfg

    def _simulate(self, group):
        from nnfbctl.engine.simulate import simulate_batch

        sim, every = group[0].setup.sim, group[0].setup.record["every"]
        if sim["integrator"] == "dop853":
            from nnfbctl.runner import run_simulation

            for m in group:
                m.trajectory = run_simulation(m.setup)
            return
        trajectories = simulate_batch(
            [m.setup.plant for m in group], [m.setup.controller for m in group],
            [m.setup.reference for m in group], t_final=sim["t_final"], dt=sim["dt"],
            method=sim["integrator"], every=every, bound=sim["bound"],
            chunk_size=self.chunk_size)
        for m, traj in zip(group, trajectories):
            m.trajectory = traj

    def _finish(self, m):
        from nnfbctl.runner import write_outputs

        out_dir = m.out_dir
        (out_dir / ".hydra").mkdir(parents=True, exist_ok=True)
        OmegaConf.save(self.job_config(m), out_dir / ".hydra" / "config.yaml")
        OmegaConf.save(OmegaConf.create(m.overrides), out_dir / ".hydra" / "overrides.yaml")
        ret = JobReturn(overrides=m.overrides, cfg=self.job_config(m), hydra_cfg=m.config,
                        working_dir=str(out_dir), task_name=str(m.config.hydra.job.name))
        if m.error is not None:
            log.error("member #%d (%s) failed: %s", m.index, " ".join(filter_overrides(
                m.overrides)), m.error)
            write_metrics(out_dir / "metrics.json", {"status": "failed", "error": m.error})
            ret.status, ret.return_value = JobStatus.COMPLETED, {"status": "failed"}
            return ret
        choices = {k: v for k, v in m.config.hydra.runtime.choices.items()
                   if not k.startswith("hydra")}
        metrics = write_outputs(out_dir, m.trajectory, m.setup, ret.cfg, choices)
        if metrics["status"] != "ok":
            log.warning("member #%d: %s at t = %s s", m.index, metrics["status"],
                        metrics.get("t_diverged", metrics["t_end"]))
        objective = ret.cfg.get("objective")
        ret.status = JobStatus.COMPLETED
        ret.return_value = metrics.get(objective) if objective else metrics
        return ret
