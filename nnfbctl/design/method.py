"""The contract between ``nnfb design`` and a design method.

A method is a frozen dataclass whose factory (``@factory("method")``) takes its settings from
``conf/method/NAME.yaml`` and the plant it designs for (checking the settings against it).
:meth:`DesignMethod.design` iterates, adding one row per iteration to the
:class:`IterationLog` it is given (what ``iterations.parquet`` and the convergence figure
show), and returns a :class:`Design`. A design that cannot go on (an initial gain that does not
stabilize, a singular least-squares problem, a gamma below what the plant admits) raises
:class:`DesignFailed`: the folder is then marked failed and keeps the iterations logged so far.
"""

import logging
import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from nnfbctl.kernel.errors import ConfigError

log = logging.getLogger("nnfb")


class DesignFailed(ConfigError):
    """The design stopped: ``key`` names the setting (or ``plant``) the reason is about."""


def plant_error(message):
    """A refusal of the plant chosen (reported under ``plant``, not under ``method``)."""
    return ConfigError("plant", message, absolute=True)


SHOWN_FIRST = 20


class IterationLog:
    """The rows of ``iterations.parquet``: ``iteration`` and the method's numbers (a cost or
    value at reference states, the change of the weights, the residual of the value
    equation). A progress line is logged for each of the first :data:`SHOWN_FIRST` iterations
    (every iteration of most designs), then for every tenth, and for the last one when the
    design ends (:meth:`close`); ``iterations.parquet`` holds them all."""

    def __init__(self, name="design"):
        self.name = name
        self.rows = []

    def add(self, **values):
        row = {"iteration": len(self.rows)}
        row.update({k: float(np.asarray(v)) for k, v in values.items()})
        self.rows.append(row)
        if self._shown(row["iteration"]):
            self._log(row)
        return row

    @staticmethod
    def _shown(i):
        return i < SHOWN_FIRST or i % 10 == 0

    def _log(self, row):
        numbers = ", ".join(f"{k} {v:.4g}" for k, v in row.items() if k != "iteration")
        log.info("%s iteration %d: %s", self.name, row["iteration"], numbers)

    def close(self):
        """Log the last iteration if its line was skipped (the numbers the design ended on)."""
        if self.rows and not self._shown(self.rows[-1]["iteration"]):
            self._log(self.rows[-1])

    def last(self, key, default=math.nan):
        return self.rows[-1].get(key, default) if self.rows else default

    def __len__(self):
        return len(self.rows)


@dataclass
class Design:
    """What a method found: ``result`` (named arrays and numbers: ``K``, ``P``, ``weights``,
    ...), the ``policy`` that ``controller=designed`` runs (``None`` for a method that designs
    no controller), ``converged``, headline numbers in ``summary`` and the settings a run of
    the policy needs (``run_overrides``: an open-loop program's horizon, ``sim.t_final=...``)."""

    result: dict
    policy: object = None
    converged: bool = True
    summary: dict = field(default_factory=dict)
    run_overrides: tuple = ()


class DesignMethod(ABC):
    """``design(plant, log) -> Design``."""

    @abstractmethod
    def design(self, plant, log: IterationLog) -> Design: ...


def iterate(log, step, state, tol, max_iterations):
    """Call ``state, row = step(state)`` and log ``row`` until its ``change`` is at most
    ``tol`` or ``max_iterations`` steps are done; return the last state and whether it
    converged. ``step`` raises :class:`DesignFailed` when the iteration cannot go on."""
    for _ in range(max_iterations):
        state, row = step(state)
        log.add(**row)
        if row["change"] <= tol:
            return state, True
    return state, False
