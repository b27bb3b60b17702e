"""``nnfb run``: the Hydra application."""

import logging
import shutil
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import RunMode

from nnfbctl.config.schema import register
from nnfbctl.errors_cli import one_line, run_and_report
from nnfbctl.paths import CONF_DIR
from nnfbctl.record.metrics import write_metrics
from nnfbctl.sweep.batched import validate_representatives
from nnfbctl.sweep.size import limit_sweep_size

register()
Sweeper.validate_batch_is_legal = validate_representatives(Sweeper.validate_batch_is_legal)
Plugins.instantiate_sweeper = limit_sweep_size(Plugins.instantiate_sweeper)
log = logging.getLogger("nnfb")


def discard_if_empty(out_dir):
    """A refused run leaves no folder behind (it holds nothing but Hydra's own files)."""
    if out_dir.is_dir() and {p.name for p in out_dir.iterdir()} <= {".hydra", "app.log"}:
        shutil.rmtree(out_dir)


def run_member(run, out_dir):
    """A sweep member that fails is recorded as failed and the sweep goes on."""
    try:
        return run()
    except Exception as ex:  # noqa: BLE001 - recorded, reported, and the sweep continues
        message = one_line(ex)
        log.error("member %s failed: %s", out_dir, message)
        out_dir.mkdir(parents=True, exist_ok=True)
        write_metrics(out_dir / "metrics.json", {"status": "failed", "error": message})
        return {"status": "failed"}


def task(cfg):
    hc = HydraConfig.get()
    choices = {k: v for k, v in hc.runtime.choices.items() if not k.startswith("hydra")}
    from nnfbctl.runner import run_experiment

    out_dir = Path(hc.runtime.output_dir)

    def run():
        return run_experiment(cfg, out_dir, choices=choices)

    def run_single():
        try:
            return run()
        except Exception:  # refused or failed before writing: no folder is left
            discard_if_empty(out_dir)
            raise
        except KeyboardInterrupt:  # before the simulation started: nothing to keep
            discard_if_empty(out_dir)
            print("nnfb: interrupted before the simulation started; nothing written",
                  file=sys.stderr)
            sys.exit(130)

    metrics = run_and_report(run_single) if hc.mode == RunMode.RUN else run_member(run, out_dir)
    if hc.mode == RunMode.RUN and metrics.get("status") == "interrupted":
        sys.exit(130)  # the outputs are written; the shell still learns of the Ctrl-C
    objective = cfg.get("objective")
    return metrics.get(objective) if objective else metrics


run_app = hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")(task)
