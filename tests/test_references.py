"""Analytic reference derivatives against automatic differentiation."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from nnfbctl.references.minimum_jerk import MinimumJerk
from nnfbctl.references.setpoint import SetPoint
from nnfbctl.references.sinusoid import Sinusoid

REFERENCES = [
    Sinusoid.lewis(),
    Sinusoid.create(amplitude=(0.1, 0.1), frequency=np.pi, phase=(np.pi / 2, 0.0)),
    MinimumJerk.create(start=(0.0, 1.0), goal=(1.0, -0.5), t_start=0.5, duration=2.0),
    SetPoint.create((0.3, -0.2)),
]


@pytest.mark.parametrize("ref", REFERENCES, ids=lambda r: type(r).__name__)
def test_derivatives_match_autodiff(ref):
    qd = lambda t: ref(t).qd
    qd_dot = lambda t: ref(t).qd_dot
    for t in np.linspace(0.05, 4.0, 37):
        np.testing.assert_allclose(jax.jacfwd(qd)(t), ref(t).qd_dot, atol=1e-10)
        np.testing.assert_allclose(jax.jacfwd(qd_dot)(t), ref(t).qd_ddot, atol=1e-9)


def test_presets():
    lewis = Sinusoid.lewis()(0.7)
    np.testing.assert_allclose(lewis.qd, [np.sin(0.7), np.cos(0.7)], atol=1e-15)
    ishihara = REFERENCES[1](0.3)
    np.testing.assert_allclose(ishihara.qd, [0.1 * np.cos(np.pi * 0.3), 0.1 * np.sin(np.pi * 0.3)],
                               atol=1e-15)


def test_minimum_jerk_rests_at_both_ends():
    ref = REFERENCES[2]
    np.testing.assert_allclose(ref(0.0).qd, [0.0, 1.0])
    np.testing.assert_allclose(ref(3.0).qd, [1.0, -0.5])
    for t in (0.0, 0.5, 2.5, 3.0):
        np.testing.assert_allclose(ref(t).qd_dot, 0.0, atol=1e-12)
    assert float(jnp.max(jnp.abs(ref(1.5).qd_dot))) > 0.5
