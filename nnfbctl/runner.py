"""One experiment from a composed config to its run folder."""

import importlib
import logging
import threading
from pathlib import Path

from nnfbctl.config.build import build, config_text, job_config
from nnfbctl.engine.simulate import simulate
from nnfbctl.progress import progress_bar
from nnfbctl.record.diagnostics import add_pe_level
from nnfbctl.record.metrics import compute_metrics, final_samples, write_metrics
from nnfbctl.record.versions import versions
from nnfbctl.runs import recording_id

log = logging.getLogger("nnfb")


def run_simulation(setup):
    sim, every = setup.sim, setup.record["every"]
    if sim["integrator"] == "dop853":
        from nnfbctl.engine.adaptive import simulate_adaptive

        return simulate_adaptive(setup.plant, setup.controller, setup.reference,
                                 t_final=sim["t_final"], dt=sim["dt"], every=every,
                                 rtol=sim["rtol"], atol=sim["atol"])
    return simulate(setup.plant, setup.controller, setup.reference, t_final=sim["t_final"],
                    dt=sim["dt"], method=sim["integrator"], every=every, bound=sim["bound"],
                    progress=progress_bar("simulating", sim["progress"]))


def write_outputs(out_dir, traj, setup, config_yaml, choices):
    """Write the configured sinks into ``out_dir``; return the metrics."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    add_pe_level(traj, setup.record["pe_window"])
    metrics = compute_metrics(traj, setup.record["final_window"])
    metrics = {"choices": choices, **metrics}
    if hasattr(setup.controller, "report"):
        metrics.update(setup.controller.report(setup.plant, setup.reference,
                                               setup.sim["t_final"]))
    sinks = setup.record["sinks"]
    if "parquet" in sinks:
        from nnfbctl.record.parquet import write_timeseries

        write_timeseries(out_dir / "timeseries.parquet", traj, config_yaml, versions())
    if "rerun" in sinks and traj.n_samples:
        from nnfbctl.record.rerun_recording import write_recording

        write_recording(out_dir / "recording.rrd", traj, setup.plant, config_yaml,
                        recording_id=recording_id(out_dir))
    if "metrics" in sinks:
        write_metrics(out_dir / "metrics.json", metrics)
    return metrics


def _relative(path):
    path = Path(path)
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path


def final_window_text(t, final_window):
    """What the final metrics were taken over: the logged samples in the final window."""
    if not len(t):
        return "(no sample logged)"
    final = t[final_samples(t, final_window)]
    if len(final) == 1:
        return f"at t = {final[0]:.4g} s (one logged sample)"
    return f"over the last {final[-1] - final[0]:.3g} s"


def report(out_dir, metrics, t):
    status = metrics["status"]
    joints = sorted(k for k in metrics if k.startswith("rms_e_final_"))
    finals = ", ".join(f"{metrics[k]:.3g}" for k in joints)
    log.info("run folder: %s", _relative(out_dir))
    log.info("status: %s   RMS e %s: [%s]   compile %.2f s, simulate %.3f s",
             status, final_window_text(t, metrics["final_window"]), finals,
             metrics["compile_seconds"], metrics["simulate_seconds"])
    if status == "diverged":
        log.warning("the run diverged at t = %.4g s; its outputs hold the samples up to t = %.4g s",
                    metrics.get("t_diverged", float("nan")), metrics["t_end"])
    elif status == "interrupted":
        log.warning("the run was interrupted; its outputs hold the samples up to t = %.4g s",
                    metrics["t_end"])


def preload(module):
    """Import ``module`` in the background (the GIL is free while XLA compiles and runs)."""
    thread = threading.Thread(target=importlib.import_module, args=(module,), daemon=True)
    thread.start()
    return thread


def run_experiment(cfg, out_dir, choices=None):
    job = job_config(cfg)
    setup = build(job)
    if "rerun" in setup.record["sinks"]:
        preload("rerun")
    traj = run_simulation(setup)
    metrics = write_outputs(out_dir, traj, setup, config_text(job), choices or {})
    report(out_dir, metrics, traj.t)
    return metrics
