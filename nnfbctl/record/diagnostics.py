"""Diagnostics derived from a run's logged signals (CATALOG 3.6).

Persistence of excitation (000): ``pe_level(t) = lambda_min( int_{t-T}^{t} Y^T Y dt )`` of the
regressor ``Y`` of the adaptive controllers, over sliding windows of length
``T = record.pe_window`` (the whole run so far while ``t < T``). The integral is the run's
``regressor_gram`` (the sum of ``Y^T Y`` over the integrator's grid points before each sample,
times ``dt``), so the level does not depend on the logging rate. The raw regressor and the sums
are dropped after use.
"""

import numpy as np


def add_pe_level(traj, window):
    for name in ("regressor", "regressor_gram"):
        traj.roles.pop(name, None)
    traj.signals.pop("regressor", None)
    gram = traj.signals.pop("regressor_gram", None)
    if gram is None or traj.n_samples < 2:
        return traj
    cumulative = gram * traj.info["dt"]
    step = traj.t[1] - traj.t[0]
    lag = max(1, int(round(window / step)))
    lower = np.maximum(np.arange(len(cumulative)) - lag, 0)
    windowed = cumulative - cumulative[lower]
    level = np.linalg.eigvalsh(windowed)[:, 0]
    traj.signals["pe_level"] = level
    traj.roles["pe_level"] = "diagnostic"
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
