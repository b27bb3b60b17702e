"""Claims of CATALOG 3.1 and 3.4 (nn) on simulated data, with stated thresholds."""

import numpy as np
import pytest

from nnfbctl import claims


def rms(x):
    return np.sqrt(np.mean(np.square(x), axis=0))


@pytest.mark.slow
def test_nn_error_at_least_3x_smaller_than_pd_after_learning():
    """002 Table 1 / 000 Theorem 1: same Kv = 20, Lam = 5, T = 20 s, final 5 s window."""
    final = {name: rms(traj["e"][traj.t >= 15.0]) for name, traj in claims.nn_vs_pd().items()}
    assert np.all(final["pd"] >= 3 * final["nn"]), final


@pytest.mark.slow
def test_nn_weights_stay_bounded():
    """||W|| and ||V|| plateau: 20 s windows after the transient peak within 5 % of each other
    and below the transient peak."""
    traj = claims.nn_weights()
    t = traj.t
    for name in ("W_norm", "V_norm"):
        v = traj[name]
        first, middle, last = (v[(t >= a) & (t < a + 20)].max() for a in (0, 20, 40))
        assert abs(last - middle) <= 0.05 * middle, (name, middle, last)
        assert last <= first * 1.05, (name, first, last)


def test_ct_approx_bounded_but_not_converging():
    """004: m1_hat = 0.85, m2_hat = 2.2, Kp = 100, Kv = 20, qd = sin t: |e| < 0.02 after 1 s,
    and the error does not vanish (final-window RMS above 1e-3 on each joint, no decay
    between 5-10 s and 15-20 s)."""
    traj = claims.ct_approx()
    t, e = traj.t, traj["e"]
    assert np.max(np.abs(e[t >= 1.0])) < 0.02
    late, later = rms(e[(t >= 5) & (t < 10)]), rms(e[t >= 15])
    assert np.all(later > 1e-3)
    assert np.all(later > 0.5 * late)


def test_ct_with_true_model_tracks_exactly():
    """e'' + Kv e' + Kp e = 0 exactly: after the transient |e| < 1e-6."""
    traj = claims.ct_exact()
    assert np.max(np.abs(traj["e"][traj.t >= 2.5])) < 1e-6
    assert np.max(np.abs(traj["e"][traj.t < 0.5])) > 1e-2  # there was a transient to remove


def test_pd_integral_term_removes_steady_gravity_error():
    pd, pid = claims.pd_integral()["pd"], claims.pd_integral()["pid"]
    assert np.max(np.abs(pd["e"][-1])) > 0.05
    assert np.max(np.abs(pid["e"][-1])) < 1e-3
