"""Headline numbers of a run, from its logged signals."""

import json
import math

import numpy as np

from nnfbctl.engine import statistics
from nnfbctl.record.atomic import atomic_path
from nnfbctl.record.diagnostics import pe_metrics


def compute_metrics(traj, final_window):
    """Per-component RMS of ``e`` over the run and over the last ``final_window`` seconds, max
    |e| in that window (the whole run if it is shorter), RMS of the input and the largest value
    of every ``*_norm`` signal, all at the integrator's rate (:mod:`nnfbctl.engine.statistics`);
    the final value of every ``*_norm``
    and ``*_hat`` signal, the Lyapunov function's first and last value, PE level, status."""
    m = {"status": traj.status, "t_end": float(traj.t[-1]) if traj.n_samples else 0.0,
         "final_window": final_window}
    if traj.t_diverged is not None:
        m["t_diverged"] = traj.t_diverged
    if traj.n_samples:
        m.update(statistics.summarize(traj.statistics, traj.input_name))
        for name, values in traj.signals.items():
            if name.endswith("_norm"):
                m[f"final_{name}"] = float(values[-1])
            elif name == "lyapunov":
                m[f"initial_{name}"] = float(values[0])
                m[f"final_{name}"] = float(values[-1])
            elif name.endswith("_hat"):
                final = np.atleast_1d(values[-1])
                for i, v in enumerate(final):
                    m[f"final_{name}" + (f"_{i + 1}" if final.size > 1 else "")] = float(v)
    m.update(pe_metrics(traj))
    m["compile_seconds"] = traj.compile_seconds
    m["simulate_seconds"] = traj.simulate_seconds
    return m


def strict_json(value):
    """``value`` with every NaN or infinity replaced by ``None``: JSON has neither, so an
    undefined figure is written as ``null``."""
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict_json(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_metrics(path, metrics, files=None):
    """Write ``metrics.json`` as strict JSON, confirmed by reading it back (see
    :func:`~nnfbctl.record.atomic.atomic_path` for ``files``)."""
    text = json.dumps(strict_json(metrics), indent=2, sort_keys=False, allow_nan=False) + "\n"

    def verify(tmp):
        found = tmp.read_text()
        if found != text:
            raise ValueError(f"{len(found)} of {len(text)} characters")

    with atomic_path(path, verify, files) as tmp:
        tmp.write_text(text)
