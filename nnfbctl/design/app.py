"""``nnfb design``: the Hydra application that runs a design method on a plant and writes the
design folder (``conf/design.yaml``; groups ``method`` and ``plant``)."""

import logging
import shlex
import sys
import time
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from hydra.core.plugins import Plugins
from hydra.core.utils import JobStatus
from hydra.experimental.callback import Callback
from hydra.types import RunMode

from nnfbctl.commands import run_folder
from nnfbctl.commands.errors_cli import exits_on_error, one_line, run_and_report
from nnfbctl.commands.sweep.member_return import MemberFailed, keeping_failed_members
from nnfbctl.config import defaults_once, guard, parse_once
from nnfbctl.config.build import build_component, check_finite, check_targets, job_config
from nnfbctl.config.schema import register
from nnfbctl.design.folder import write_design_folder
from nnfbctl.design.linear_quadratic import linear_closed_loop, poles_stable
from nnfbctl.design.method import DesignFailed, IterationLog
from nnfbctl.kernel import interrupts
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.paths import CONF_DIR, display_path
from nnfbctl.record.versions import versions

register()
guard.install()
parse_once.install()
defaults_once.install()
run_folder.install()
Plugins.instantiate_launcher = keeping_failed_members(Plugins.instantiate_launcher)
log = logging.getLogger("nnfb")
DESIGN_GROUPS = ("plant", "method")
EXIT_STATUS = {"failed": lambda: 1, "interrupted": interrupts.exit_status}


class Stopped(Exception):
    """The design stopped (failed or interrupted) after its folder was written."""

    def __init__(self, status, message):
        self.status = status
        super().__init__(message)


def build_design(job):
    """The plant and the method of a design job, checked (a refused config raises
    :class:`~nnfbctl.kernel.errors.ConfigError`)."""
    for key in job:
        if key not in DESIGN_GROUPS:
            raise ConfigError(key, f"no such key; allowed: {', '.join(DESIGN_GROUPS)}")
    for group in DESIGN_GROUPS:
        if not isinstance(job.get(group), dict):
            raise ConfigError(group, f"must be a config group, got {job.get(group)!r}")
    check_targets(job)
    check_finite(job)
    plant = build_component(job["plant"], "plant")
    method = build_component(job["method"], "method", plant=plant)
    return plant, method


def design_with_method(*overrides):
    """``(plant, method, Design, rows)`` of ``nnfb design OVERRIDES``, without a folder."""
    from nnfbctl.config.compose import compose

    plant, method = build_design(job_config(compose(list(overrides), config_name="design")))
    iterations = IterationLog()
    return plant, method, method.design(plant, iterations), iterations.rows


def compute_design(*overrides):
    """The design ``nnfb design OVERRIDES`` computes, without a folder: ``(plant, Design,
    rows)`` (for the claims and the library)."""
    plant, _, design, rows = design_with_method(*overrides)
    return plant, design, rows


def run_design(cfg, out_dir, choices, overrides=()):
    """Design, write the folder, report; the design document. A failed or interrupted design
    writes its folder with the iterations done and raises :class:`Stopped`."""
    job = job_config(cfg)
    plant, method = build_design(job)
    name = choices.get("method", type(method).__name__)
    iterations = IterationLog(name)
    document = {"method": name, "plant": choices.get("plant"),
                "plant_overrides": [o for o in overrides if o.startswith("plant.")],
                "config": job,
                "versions": versions()}
    start = time.perf_counter()
    try:
        design = method.design(plant, iterations)
    except (DesignFailed, KeyboardInterrupt) as stop:
        iterations.close()
        status = "failed" if isinstance(stop, DesignFailed) else "interrupted"
        error = str(stop) if status == "failed" else "interrupted"
        document.update(status=status, error=error, iterations=len(iterations),
                        design_seconds=time.perf_counter() - start)
        with interrupts.held():
            write_design_folder(out_dir, document, iterations.rows, f"{name}: {status}")
        raise Stopped(status, f"{error} ({display_path(out_dir)} is marked {status}; it holds "
                      f"the {len(iterations)} iteration(s) done)") from None
    iterations.close()
    document.update(status="converged" if design.converged else "not_converged",
                    iterations=len(iterations), design_seconds=time.perf_counter() - start,
                    summary=design.summary, result=design.result,
                    controller=None if design.policy is None else design.policy.to_json(),
                    run_overrides=list(design.run_overrides))
    linear = None if design.policy is None else linear_closed_loop(plant, design.policy)
    if linear is not None:
        poles = linear["poles"]
        stable = poles_stable(poles, plant.discrete_time)
        document["closed_loop"] = {"time": "discrete" if plant.discrete_time else "continuous",
                                   "sample_time": plant.sample_time,
                                   "poles_real": poles.real, "poles_imag": poles.imag,
                                   "stable": bool(stable)}
        linear["sample_time"] = plant.sample_time if plant.discrete_time else 0.0
    with interrupts.held():
        write_design_folder(out_dir, document, iterations.rows,
                            f"{name} on {document['plant']}", linear)
    report(out_dir, document, plant)
    return document


def report(out_dir, document, plant):
    log.info("design folder: %s", display_path(out_dir))
    log.info("status: %s after %d iteration(s) (%.3g s)", document["status"],
             document["iterations"], document["design_seconds"])
    for key, value in document["summary"].items():
        log.info("  %s: %s", key, f"{value:.6g}" if isinstance(value, float) else value)
    if document["status"] == "not_converged":
        log.warning("the iteration did not converge within method.max_iterations; the folder "
                    "holds the last iterate")
    closed_loop = document.get("closed_loop")
    if closed_loop is not None:
        gain = np.asarray(document["controller"]["K"])
        rows = "; ".join(", ".join(f"{v:.6g}" for v in row) for row in np.atleast_2d(gain))
        log.info("  gain K = [%s]  (u = -K %s)", rows,
                 "y" if document["controller"]["law"] == "output_feedback" else "x")
        poles = np.asarray(closed_loop["poles_real"]) + 1j * np.asarray(closed_loop["poles_imag"])
        shown = ", ".join(f"{p.real:.6g}" if abs(p.imag) < 1e-12 else f"{p:.6g}" for p in poles)
        period = closed_loop.get("sample_time")
        when = closed_loop["time"] + " time" + (f", T = {period:g} s" if period else "")
        log.info("  closed-loop poles (%s, linearized at 0): %s: %s", when, shown,
                 "stable" if closed_loop["stable"] else "NOT stable")
        log.info("  K, A, B, C and the poles for MATLAB: %s",
                 display_path(Path(out_dir) / "controller.mat"))
    if document["controller"] is not None:
        words = [f"plant={document['plant']}", *document["plant_overrides"],
                 "controller=designed", f"controller.design={display_path(out_dir)}"]
        words += ["sim=map"] if plant.discrete_time else []
        words += document["run_overrides"]
        log.info("run it: nnfb run %s", " ".join(shlex.quote(w) for w in words))


def task(cfg):
    hc = HydraConfig.get()
    choices = {k: v for k, v in hc.runtime.choices.items() if not k.startswith("hydra")}
    out_dir = Path(hc.runtime.output_dir)
    def attempt():
        run_folder.raise_job_file_error()
        try:
            return run_design(cfg, out_dir, choices, list(hc.overrides.task))
        except Stopped as stop:  # the folder is written: not a refusal to undo
            return stop

    with interrupts.handled():
        if hc.mode == RunMode.RUN:
            outcome = run_and_report(attempt)
        else:
            try:
                outcome = attempt()
            except Exception as ex:  # noqa: BLE001 - a sweep member's failure is recorded
                log.error("member %s failed: %s", out_dir, one_line(ex))
                raise MemberFailed({"status": "failed", "error": one_line(ex)}) from None
    if isinstance(outcome, Stopped):
        print(f"nnfb: error: {outcome}" if outcome.status == "failed" else f"nnfb: {outcome}",
              file=sys.stderr)
        if hc.mode == RunMode.RUN:
            sys.exit(EXIT_STATUS[outcome.status]())
        if outcome.status == "failed":
            raise MemberFailed({"status": "failed", "error": str(outcome)})
        return {"status": outcome.status}
    document = outcome
    return {"status": document["status"], **document["summary"]}


class DesignSweep(Callback):
    """A design sweep (``nnfb design -m``): its folder locked while it runs, each member's
    status counted as it ends, and one line at the end; exits with 130 (143 after SIGTERM) if
    the sweep was interrupted, else with 1 if a member failed (the others are designed all the
    same)."""

    @exits_on_error
    def on_multirun_start(self, config, **kwargs):
        run_folder.install_for_sweeper()
        self.folder = Path(str(config.hydra.sweep.dir))
        self.lock = run_folder.claim_sweep(self.folder, [])
        self.statuses = []

    def on_job_end(self, config, job_return, **kwargs):
        if HydraConfig.get().mode == RunMode.MULTIRUN:
            self.statuses.append("failed" if job_return.status is JobStatus.FAILED
                                 else job_return.return_value["status"])

    def on_multirun_end(self, config, **kwargs):
        self.lock.release()
        statuses = self.statuses
        log.info("design sweep: %s (%d members: %s)", display_path(self.folder), len(statuses),
                 ", ".join(f"{statuses.count(s)} {s}" for s in dict.fromkeys(statuses)))
        failed = statuses.count("failed")
        if failed:
            log.error("%d of %d design members failed (each said why above)",
                      failed, len(statuses))
        if "interrupted" in statuses or interrupts.received():
            sys.exit(interrupts.exit_status())
        if failed:
            sys.exit(1)


design_app = hydra.main(config_path=str(CONF_DIR), config_name="design",
                        version_base="1.3")(task)
