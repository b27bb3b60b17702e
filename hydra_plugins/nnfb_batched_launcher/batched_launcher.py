"""Registers ``hydra/launcher=batched``; the work is in :mod:`nnfbctl.commands.sweep.batched` (and
the modules beside it), imported when a sweep starts: Hydra imports this module in every process, a
single run included."""

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore
from hydra.plugins.launcher import Launcher


@dataclass
class BatchedLauncherConf:
    _target_: str = "hydra_plugins.nnfb_batched_launcher.batched_launcher.BatchedLauncher"
    chunk_size: int = 64  # members per vmapped call (bounds peak memory)
    large_sweep: int = 50  # above this many members, write only metrics unless record.sinks is set
    workers: int = 0  # processes sharing a sweep of >= 4 chunks each (0: one per CPU core)
    max_members: int = 10000  # a larger sweep is refused before it is expanded


ConfigStore.instance().store(
    group="hydra/launcher", name="batched", node=BatchedLauncherConf, provider="nnfb"
)


class BatchedLauncher(Launcher):
    """Hydra looks for launchers under ``hydra_plugins``; this one hands the sweep to a
    :class:`~nnfbctl.commands.sweep.batched.BatchedSweep` (its options too: ``max_members``,
    ...)."""

    def __init__(self, **options):
        from nnfbctl.commands.sweep.batched import BatchedSweep

        self.sweep = BatchedSweep(**options)

    def setup(self, **context):
        self.sweep.setup(**context)

    def launch(self, job_overrides, initial_job_idx):
        return self.sweep.launch(job_overrides, initial_job_idx)

    def __getattr__(self, name):
        if name == "sweep":  # not set yet: no options to hand on
            raise AttributeError(name)
        return getattr(self.sweep, name)
