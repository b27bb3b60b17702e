"""``nnfb run``: the Hydra application."""

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode

from nnfbctl.config.schema import register
from nnfbctl.errors_cli import run_and_report
from nnfbctl.paths import CONF_DIR

register()


def task(cfg):
    hc = HydraConfig.get()
    choices = {k: v for k, v in hc.runtime.choices.items() if not k.startswith("hydra")}
    from nnfbctl.runner import run_experiment

    if hc.mode == RunMode.RUN:
        metrics = run_and_report(lambda: run_experiment(cfg, hc.runtime.output_dir, choices))
    else:
        metrics = run_experiment(cfg, hc.runtime.output_dir, choices=choices)
    objective = cfg.get("objective")
    return metrics.get(objective) if objective else metrics


run_app = hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")(task)
