"""``nnfb run``: the Hydra application."""

import logging
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import RunMode

from nnfbctl.commands import run_folder
from nnfbctl.commands.errors_cli import one_line, run_and_report
from nnfbctl.commands.run_folder import undo_run
from nnfbctl.commands.sweep.member_return import (
    MemberFailed,
    is_failure_record,
    keeping_failed_members,
)
from nnfbctl.commands.sweep.overrides import validate_representatives
from nnfbctl.commands.sweep.size import limit_sweep_size
from nnfbctl.commands.sweep.summary import listing_members
from nnfbctl.config import compose_once, defaults_once, guard, parse_once
from nnfbctl.config.schema import register
from nnfbctl.kernel import interrupts
from nnfbctl.kernel.paths import CONF_DIR

register()
guard.install()
compose_once.install()
parse_once.install()
defaults_once.install()
run_folder.install()
Sweeper.validate_batch_is_legal = validate_representatives(Sweeper.validate_batch_is_legal)
Plugins.instantiate_launcher = keeping_failed_members(listing_members(Plugins.instantiate_launcher))
Plugins.instantiate_sweeper = limit_sweep_size(Plugins.instantiate_sweeper)
log = logging.getLogger("nnfb")
# exit status of a single run that stopped early (130/143 after Ctrl-C/SIGTERM, 3 diverged)
SINGLE_RUN_EXIT = {"interrupted": interrupts.exit_status, "diverged": lambda: 3}


def run_member(run, out_dir):
    """A sweep member that fails is recorded as failed and the sweep goes on."""
    try:
        return run()
    except Exception as ex:  # noqa: BLE001 - recorded, reported, and the sweep continues
        message = one_line(ex)
        log.error("member %s failed: %s", out_dir, message)
        from nnfbctl.commands.runner import write_status

        try:
            write_status(out_dir, {"status": "failed", "error": message})
        except OSError as failed:  # a full disk: the summary marks it failed, without its error
            log.error("member %s: %s", out_dir, one_line(failed))
        return {"status": "failed", "error": message}


def task(cfg):
    hc = HydraConfig.get()
    choices = {k: v for k, v in hc.runtime.choices.items() if not k.startswith("hydra")}
    from nnfbctl.commands.runner import run_experiment

    out_dir = Path(hc.runtime.output_dir)

    def run():
        run_folder.raise_job_file_error()
        return run_experiment(cfg, out_dir, choices=choices)

    def run_single():
        """A run refused or failing leaves its folder as it found it."""
        try:
            return run()
        except Exception:
            undo_run()
            raise
        except interrupts.HeldInterrupt:
            print("nnfb: interrupted while the outputs were written; they were completed first",
                  file=sys.stderr)
            sys.exit(interrupts.exit_status())
        except KeyboardInterrupt:  # before the outputs were written: nothing to keep
            undo_run()
            print("nnfb: interrupted before the outputs were written; nothing written",
                  file=sys.stderr)
            sys.exit(interrupts.exit_status())

    metrics = run_and_report(run_single) if hc.mode == RunMode.RUN else run_member(run, out_dir)
    if hc.mode == RunMode.RUN and metrics.get("status") in SINGLE_RUN_EXIT:
        sys.exit(SINGLE_RUN_EXIT[metrics["status"]]())  # the outputs are written all the same
    if is_failure_record(metrics):  # a sweep member: its folder says so; FAILED to Hydra
        raise MemberFailed(metrics)
    objective = cfg.get("objective")
    return metrics.get(objective) if objective else metrics


task.nnfb_run = True  # the batched launcher simulates the members of this task itself
run_app = hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")(task)
