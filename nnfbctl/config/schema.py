"""Structured-config schemas of the groups without a ``_target_`` (registered in Hydra's
ConfigStore, so a typo or a wrong type in ``sim``, ``record`` or ``gains`` fails at compose time).
They are stored at the store's root (``sim_schema``, ...), not in a group: a group would be listed
among the user's choices by ``nnfb run --help`` and by tab completion.

Component groups (``plant``, ``controller``, ``reference``) are checked against the signature of
their ``_target_`` instead (:mod:`nnfbctl.config.build`), so a new component needs no schema.
"""

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore

INTEGRATORS = ("rk4", "euler", "dop853", "map")
SINKS = ("parquet", "rerun", "metrics")


@dataclass
class SimSchema:
    integrator: str = "rk4"
    dt: float = 1e-3
    t_final: float = 10.0
    seed: int = 0
    bound: float = 1e6  # |state| beyond this counts as divergence
    rtol: float = 1e-10  # adaptive integrator only
    atol: float = 1e-10
    progress: bool = True  # progress bar on a terminal


@dataclass
class RecordSchema:
    every: int = 10  # log every N integrator steps
    final_window: float = 5.0  # seconds at the end over which final metrics are taken
    pe_window: float = 2.0  # sliding window of the persistence-of-excitation level
    sinks: list[str] = field(default_factory=lambda: list(SINKS))
    # a run whose log (samples x signals x 8 bytes, held in memory) would be larger is refused
    max_log_bytes: float = 2e9


@dataclass
class GainsSchema:
    # scalar, per-joint list (diagonal) or full matrix
    Kv: Any = 20.0
    Lam: Any = 5.0
    Kp: Any = 100.0


SCHEMAS = {"sim": SimSchema, "record": RecordSchema, "gains": GainsSchema}


def register():
    """Store the schemas (once: a node stored again is a new node, and a new state of the
    search path for :mod:`nnfbctl.config.defaults_once`)."""
    cs = ConfigStore.instance()
    for group, schema in SCHEMAS.items():
        if f"{group}_schema.yaml" not in cs.repo:
            cs.store(name=f"{group}_schema", node=schema)
