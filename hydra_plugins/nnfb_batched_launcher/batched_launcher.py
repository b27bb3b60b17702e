"""Registers ``hydra/launcher=batched``; the work is in :mod:`nnfbctl.sweep.batched` (and the
modules beside it)."""

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore

from nnfbctl.sweep.batched import BatchedSweep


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


class BatchedLauncher(BatchedSweep):
    """Hydra looks for launchers under ``hydra_plugins``."""
