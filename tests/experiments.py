"""Run an experiment file of experiments/ in-process: compose, build, simulate, diagnose."""

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from nnfbctl.config.build import build
from nnfbctl.config.schema import register
from nnfbctl.paths import CONF_DIR
from nnfbctl.record.diagnostics import add_pe_level
from nnfbctl.runner import run_simulation


def compose_experiment(name, *overrides):
    register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        chosen = [f"experiment={name}"] if name else []
        return compose(config_name="config", overrides=[*chosen, *overrides])


def run_experiment_file(name, *overrides):
    """``(setup, trajectory)`` of ``nnfb run experiment=NAME OVERRIDES``."""
    setup = build(compose_experiment(name, *overrides))
    traj = run_simulation(setup)
    add_pe_level(traj, setup.record["pe_window"])
    return setup, traj
