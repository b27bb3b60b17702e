"""Headline numbers of a run, from its logged signals."""

import json
import math

import numpy as np

from nnfbctl.record.atomic import atomic_path
from nnfbctl.record.diagnostics import pe_metrics


def _rms(x, axis=0):
    return np.sqrt(np.mean(np.square(x), axis=axis))


def compute_metrics(traj, final_window):
    """Per-joint RMS of ``e`` over the run and over the last ``final_window`` seconds, max |e| in
    that window (the whole run if it is shorter), RMS ``tau``, the final value of every
    ``*_norm`` and ``*_hat`` signal, PE level, status."""
    m = {"status": traj.status, "t_end": float(traj.t[-1]) if traj.n_samples else 0.0,
         "final_window": final_window}
    if traj.t_diverged is not None:
        m["t_diverged"] = traj.t_diverged
    if traj.n_samples:
        e, tau = traj["e"], traj["tau"]
        final = traj.t >= traj.t[-1] - final_window - 1e-12
        for name, values in (
            ("rms_e", _rms(e)),
            ("rms_e_final", _rms(e[final])),
            ("max_abs_e_final", np.max(np.abs(e[final]), axis=0)),
            ("rms_tau", _rms(tau)),
        ):
            for i, v in enumerate(values):
                m[f"{name}_{i + 1}"] = float(v)
        m["rms_e"] = float(_rms(e.ravel()))
        m["rms_e_final"] = float(_rms(e[final].ravel()))
        for name, values in traj.signals.items():
            if name.endswith("_norm"):
                m[f"final_{name}"] = float(values[-1])
                m[f"max_{name}"] = float(np.max(values))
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


def write_metrics(path, metrics):
    text = json.dumps(strict_json(metrics), indent=2, sort_keys=False, allow_nan=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text + "\n")
