"""Quantities the claims measure on a trajectory."""

import numpy as np


def rms(x):
    """Root mean square over the samples (per column)."""
    return np.sqrt(np.mean(np.square(x), axis=0))


def window(traj, start, end=np.inf):
    """The samples with ``start <= t < end``."""
    return (traj.t >= start) & (traj.t < end)


def final_rms(traj, name="e", seconds=5.0):
    """RMS of signal ``name`` over the final ``seconds`` of the run (per column)."""
    return rms(traj[name][traj.t >= traj.t[-1] - seconds])


def integrated(traj, name):
    """The integral of a logged signal over the run (trapezoids on the logged samples)."""
    values, t = traj[name], traj.t
    return float(np.sum((values[1:] + values[:-1]) / 2 * np.diff(t)))
