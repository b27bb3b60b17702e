"""Diagnostics derived from a run's logged signals (CATALOG 3.6).

Persistence of excitation (000): ``pe_level(t) = lambda_min( int_{t-T}^{t} Y^T Y dt )`` of the
regressor ``Y`` of the adaptive controllers, over sliding windows of length
``T = record.pe_window`` (the whole run so far while ``t < T``). The integral is the run's
``regressor_gram`` (the sum of ``Y^T Y`` over the integrator's grid points before each sample,
times ``dt``), so the level does not depend on the logging rate; for the adaptive integrator it
is built from the logged regressor by the rectangle rule at the logging interval. The raw
regressor and the sums are dropped after use.
"""

import numpy as np


def _gram_sums(traj):
    """Cumulative ``int_0^t Y^T Y dt`` at every sample."""
    Y = traj.signals.pop("regressor", None)
    traj.roles.pop("regressor", None)
    gram = traj.signals.pop("regressor_gram", None)
    traj.roles.pop("regressor_gram", None)
    if gram is not None:
        return gram * traj.info["dt"]
    if Y is None or traj.n_samples < 2:
        return None
    step = traj.t[1] - traj.t[0]
    per_sample = np.einsum("tki,tkj->tij", Y, Y) * step
    return np.concatenate([np.zeros_like(per_sample[:1]), np.cumsum(per_sample, axis=0)[:-1]])


def add_pe_level(traj, window):
    cumulative = _gram_sums(traj)
    if cumulative is None or traj.n_samples < 2:
        return traj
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
