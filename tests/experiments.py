"""Run an experiment file of experiments/ in-process: compose, build, simulate, diagnose."""

from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.record.diagnostics import add_pe_level
from nnfbctl.runner import run_simulation


def compose_experiment(name, *overrides):
    return compose([*([f"experiment={name}"] if name else []), *overrides])


def run_experiment_file(name, *overrides):
    """``(setup, trajectory)`` of ``nnfb run experiment=NAME OVERRIDES``."""
    setup = build(compose_experiment(name, *overrides))
    traj = run_simulation(setup)
    add_pe_level(traj, setup.record["pe_window"])
    return setup, traj
