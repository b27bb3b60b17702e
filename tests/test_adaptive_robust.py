"""Adaptive and robust controllers (CATALOG 1.3, 1.4, 3.1-3.3, 3.6): regressors, design equations
and bad parameters (their experiments' claims: ``nnfbctl/evidence/claims/adaptive.py``)."""

import jax.numpy as jnp
import numpy as np
import pytest

from nnfbctl.config.build import build
from nnfbctl.controllers.adaptive.adaptive_ct import lyapunov_P
from nnfbctl.controllers.adaptive.modeling_error import gain_condition
from nnfbctl.evidence.claims import compose_experiment
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.plants.lagrange1 import Lagrange1
from nnfbctl.plants.linear2 import Linear2
from nnfbctl.plants.twolink import TwoLinkArm

rng = np.random.default_rng(7)


@pytest.mark.parametrize("plant,friction", [
    (TwoLinkArm.create(friction_viscous=(0.3, 0.2), friction_coulomb=(0.5, 0.1)), True),
    (TwoLinkArm.create(), False),
    (Linear2.create(), False),
    (Lagrange1.create(), False),
], ids=["twolink+friction", "twolink", "linear2", "lagrange1"])
def test_regressor_reproduces_model_terms(plant, friction):
    model, n = plant.model, plant.n_joints
    theta = model.parameter_vector(friction)
    for _ in range(30):
        q, qdot, z1, z2 = (jnp.asarray(rng.normal(size=n) * 2) for _ in range(4))
        Y = model.regressor(q, qdot, z1, z2, friction)
        assert Y.shape == (n, len(model.parameter_names(friction)))
        lhs = Y @ theta + model.known_terms(q, qdot, z1, z2)
        np.testing.assert_allclose(lhs, model.lewis_f(q, qdot, z1, z2), rtol=1e-12, atol=1e-12)


def test_twolink_friction_regressor_against_the_arm_equations():
    """``Y theta = M zeta1 + Vm zeta2 + G + F`` with the arm's terms written out here from
    CATALOG 1.1 and the friction ``Fv qdot + Fc sign(qdot)`` at the measured ``qdot`` (the
    plant's), not at ``zeta2 = qr'``, at random states where the two differ."""
    m1, m2, a1, a2, g = 0.8, 2.3, 1.0, 1.0, 9.8
    fv, fc = np.array([0.3, 0.2]), np.array([0.5, 0.1])
    model = TwoLinkArm.create(friction_viscous=fv, friction_coulomb=fc).model
    theta = np.array([m1, m2, *fv, *fc])
    for _ in range(30):
        q, qdot, z1, z2 = (rng.normal(size=2) * 2 for _ in range(4))
        c2, s2 = np.cos(q[1]), np.sin(q[1])
        M = np.array([[(m1 + m2) * a1**2 + m2 * a2**2 + 2 * m2 * a1 * a2 * c2,
                       m2 * a2**2 + m2 * a1 * a2 * c2],
                      [m2 * a2**2 + m2 * a1 * a2 * c2, m2 * a2**2]])
        Vm = m2 * a1 * a2 * s2 * np.array([[-qdot[1], -(qdot[0] + qdot[1])], [qdot[0], 0.0]])
        G = np.array([(m1 + m2) * g * a1 * np.cos(q[0]) + m2 * g * a2 * np.cos(q[0] + q[1]),
                      m2 * g * a2 * np.cos(q[0] + q[1])])
        F = fv * qdot + fc * np.sign(qdot)
        Y = np.asarray(model.regressor(*(jnp.asarray(x) for x in (q, qdot, z1, z2)), True))
        np.testing.assert_allclose(Y @ theta, M @ z1 + Vm @ z2 + G + F, rtol=1e-12, atol=1e-12)


def test_craig_P_solves_the_lyapunov_equation_and_matches_004():
    kp, kv = 100.0, 20.0
    P = lyapunov_P(kp * np.eye(2), kv * np.eye(2))
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-kp * np.eye(2), -kv * np.eye(2)]])
    Q = np.diag([kp / 2, kp / 2, kv - 0.5, kv - 0.5])
    np.testing.assert_allclose(A.T @ P + P @ A, -Q, atol=1e-9)
    I2 = np.eye(2)
    expected = 0.5 * np.block([[(kp + 0.5 * kv) * I2, 0.5 * I2], [0.5 * I2, I2]])
    np.testing.assert_allclose(P, expected, atol=1e-9)


def test_gain_condition_against_hand_computation():
    """003 eq. 19 for the two-link arm: omega_M = ||M(q2 = 0)||_F, C_V = m2 a1 a2 times the
    largest singular value of [[-u2, -(u1 + u2)], [u1, 0]] over unit u (sampled densely here),
    Kp = 100 I, Kv = 20 I fails, 70 I holds."""
    model = TwoLinkArm.create().model
    M0 = np.array([[10.0, 4.6], [4.6, 2.3]])
    out = gain_condition(model, 100 * np.eye(2), 20 * np.eye(2), max_qd_dot=0.1 * np.pi)
    assert out["omega_M"] == pytest.approx(np.linalg.norm(M0), rel=1e-9)
    phi = np.linspace(0, 2 * np.pi, 20001)
    u1, u2 = np.cos(phi), np.sin(phi)
    B = np.stack([np.stack([-u2, -(u1 + u2)], -1), np.stack([u1, 0 * u1], -1)], -2)
    assert out["C_V"] == pytest.approx(2.3 * np.linalg.norm(B, ord=2, axis=(1, 2)).max(), rel=1e-3)
    c = out["C_V"] * 0.1 * np.pi
    required = c + np.sqrt(c**2 + 2 * out["omega_M"] * np.sqrt(2) * 100 + 4 * 2 * c**2)
    assert out["required_kappa_v"] == pytest.approx(required, rel=1e-9)
    assert not out["satisfied"]
    assert gain_condition(model, 100 * np.eye(2), 70 * np.eye(2), 0.1 * np.pi)["satisfied"]


@pytest.mark.parametrize("overrides,message", [
    (["controller=slotine_li", "controller.Gamma=-1"], "controller.Gamma: must be symmetric"),
    (["controller=adaptive_lip", "controller.Gamma=[1,0]"], "controller.Gamma: must be symmetric"),
    (["controller=robust", "controller.eps=0"], "controller.eps: must be > 0"),
    (["controller=adaptive_robust", "controller.eps=-0.1"], "controller.eps: must be > 0"),
    (["controller=adaptive_ct", "controller.theta0=[0.05,1.0]"],
     "controller.theta0: the box [lower, upper]"),
    (["controller=modeling_error", "controller.gamma=0"], "controller.gamma: must be > 0"),
    (["controller=robust", "+controller.nominal.m3=1"], "controller.nominal.m3: not a parameter"),
    (["controller=nn", "controller.F=0"], "controller.F: must be > 0"),
    (["controller=nn", "controller.hidden=0"], "controller.hidden: must be an integer >= 1"),
    (["controller=pd", "controller.Ki=-2"], "controller.Ki: must be symmetric positive definite"),
    (["controller=ct_approx", "plant=linear2"], "controller.m1_hat: ct_approx estimates"),
])
def test_bad_parameters_are_refused(overrides, message):
    with pytest.raises(ConfigError) as info:
        build(compose_experiment(None, *overrides))
    assert message in str(info.value)
