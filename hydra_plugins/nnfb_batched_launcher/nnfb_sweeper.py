"""Registers ``hydra/sweeper=nnfb``: Hydra's basic sweeper, validating each batch by composing
one member per distinct set of config-group choices instead of every member (a 1000-member
gain sweep would otherwise be composed twice). Members refused for their values are recorded
as failed by the launcher and the sweep goes on."""

from dataclasses import dataclass
from typing import Dict, Optional

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.config_store import ConfigStore

from nnfbctl.sweep.batched import value_overrides


@dataclass
class NnfbSweeperConf:
    _target_: str = "hydra_plugins.nnfb_batched_launcher.nnfb_sweeper.NnfbSweeper"
    max_batch_size: Optional[int] = None
    params: Optional[Dict[str, str]] = None


ConfigStore.instance().store(
    group="hydra/sweeper", name="nnfb", node=NnfbSweeperConf, provider="nnfb"
)


class NnfbSweeper(BasicSweeper):
    def validate_batch_is_legal(self, batch):
        representatives = {}
        for overrides in batch:
            split = value_overrides(overrides)
            key = tuple(split[0]) if split is not None else tuple(overrides)
            representatives.setdefault(key, overrides)
        super().validate_batch_is_legal(list(representatives.values()))
