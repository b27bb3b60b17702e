"""Diagnostics derived from a run's logged signals (CATALOG 3.6).

Persistence of excitation (000): ``pe_level(t) = lambda_min( int_{t-T}^{t} Y^T Y dt )`` of the
regressor ``Y`` logged by the adaptive controllers, over sliding windows of length
``T = record.pe_window`` (the whole run so far while ``t < T``), the integral taken by the
rectangle rule at the logging interval. The raw regressor is dropped after use.
"""

import numpy as np


def add_pe_level(traj, window):
    Y = traj.signals.pop("regressor", None)
    if Y is None or traj.n_samples < 2:
        return traj
    step = traj.t[1] - traj.t[0]
    gram = np.einsum("tki,tkj->tij", Y, Y) * step
    cumulative = np.concatenate([np.zeros_like(gram[:1]), np.cumsum(gram, axis=0)])
    lag = max(1, int(round(window / step)))
    upper = np.arange(1, len(gram) + 1)
    lower = np.maximum(upper - lag, 0)
    windowed = cumulative[upper] - cumulative[lower]
    traj.signals["pe_level"] = np.linalg.eigvalsh(windowed)[:, 0]
    traj.info["pe_window"] = window
    return traj


def pe_metrics(traj):
    """Smallest and final PE level over the full windows."""
    if "pe_level" not in traj.signals:
        return {}
    window = traj.info.get("pe_window", 0.0)
    full = traj.t >= window - 1e-12
    level = traj["pe_level"][full] if full.any() else traj["pe_level"]
    return {"pe_window": window, "pe_level_min": float(level.min()),
            "pe_level_final": float(level[-1])}
