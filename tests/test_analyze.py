"""``nnfb analyze`` (nnfbctl/commands/analyze.py): a plant linearized about an equilibrium and a
design's loop, against closed forms and independent computations: a second-order system's
poles, overshoot and phase margin; an arm's Jacobian by finite differences and its holding
torque by its gravity; the LQR loop's guaranteed margins (Kalman 1964: phase at least 60
degrees, stable for any gain above one half)."""

import json

import numpy as np
import pytest
from conftest import nnfb

from nnfbctl.commands.analyze import load_analysis

SECOND_ORDER = ("plant=linear", "plant.A=[[0,1],[-1,-0.5]]", "plant.B=[[0],[1]]",
                "plant.C=[[1,0]]")  # G(s) = 1 / (s^2 + 0.5 s + 1): zeta = 0.25, wn = 1


def analyze(tmp_path, *args, name="a"):
    result = nnfb("analyze", *args, "-o", name, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    return load_analysis(tmp_path / name), result.stdout


def test_a_second_order_system_against_its_closed_forms(tmp_path):
    document, printed = analyze(tmp_path, *SECOND_ORDER)
    np.testing.assert_allclose(np.sort_complex(document["poles"]),
                               np.sort_complex(np.roots([1, 0.5, 1])), atol=1e-12)
    assert document["stable"] and document["zeros"].size == 0
    np.testing.assert_allclose(document["dc_gain"], [[1.0]], atol=1e-12)
    zeta = 0.25
    overshoot = 100 * np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))  # 44.4 %
    assert document["step"]["overshoot_percent"] == pytest.approx(overshoot, abs=0.5)
    crossover = np.sqrt(1.75)  # |G(jw)| = 1: w^4 - 1.75 w^2 = 0
    phase = -np.degrees(np.arctan2(0.5 * crossover, 1 - crossover**2))
    margins = document["margins"]
    assert margins["gain_crossover"] == pytest.approx(crossover, rel=1e-6)
    assert margins["phase_margin_deg"] == pytest.approx(180 + phase, abs=1e-4)
    assert margins["gain_margin"] is None  # infinite: the phase never reaches -180 degrees
    assert "overshoot 44.4" in printed and "margins: gain inf (no phase crossover)" in printed
    assert {p.name for p in (tmp_path / "a").iterdir()} == {
        "analysis.json", "step.png", "bode.png", "nyquist.png"}


def test_an_arm_is_linearized_about_the_rest_its_gravity_holds(tmp_path):
    """At rest at q = (0.5, -0.3) the holding torque is the arm's G(q), and A, B are the
    finite differences of its dynamics (central, step 1e-6)."""
    from nnfbctl.config.build import job_config
    from nnfbctl.config.compose import compose
    from nnfbctl.kernel.registry import build_component

    document, _ = analyze(tmp_path, "plant=twolink", "--at", "0.5,-0.3,0,0")
    plant = build_component(job_config(compose(["plant=twolink"]))["plant"], "plant")
    x = np.array([0.5, -0.3, 0.0, 0.0])
    u = np.asarray(document["operating_point"]["u"])
    np.testing.assert_allclose(u, plant.model.G(x[:2]), rtol=1e-10)

    def f(state, torque):
        return np.asarray(plant.dynamics(0.0, state, torque))

    h = 1e-6
    A = np.column_stack([(f(x + h * e, u) - f(x - h * e, u)) / (2 * h) for e in np.eye(4)])
    B = np.column_stack([(f(x, u + h * e) - f(x, u - h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(document["A"], A, atol=1e-6)
    np.testing.assert_allclose(document["B"], B, atol=1e-6)
    assert document["output"] == "q" and not document["stable"]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["analysis.json"]


@pytest.mark.parametrize("design, discrete", [
    (("method=kleinman", "plant.A=[[0,1],[2,-1]]", "method.K0=[[4,4]]"), False),
    (("plant=linear_discrete", "method=howard", "method.K0=[[2,2]]"), True)])
def test_a_design_loop_has_its_closed_loop_poles_and_the_lqr_margins(tmp_path, design,
                                                                     discrete):
    done = nnfb("design", *design, "hydra.run.dir=d", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    document, _ = analyze(tmp_path, "--design", "d")
    closed = json.loads((tmp_path / "d" / "design.json").read_text())["closed_loop"]
    np.testing.assert_allclose(np.sort_complex(document["poles"]), np.sort_complex(
        np.array(closed["poles_real"]) + 1j * np.array(closed["poles_imag"])), atol=1e-10)
    assert document["stable"] and document["sample_time"] == (0.1 if discrete else None)
    if not discrete:  # Kalman's return difference |1 + L(jw)| >= 1 of a continuous LQR
        assert document["margins"]["phase_margin_deg"] >= 60.0
        assert document["margins"]["gain_margin"] <= 0.5


@pytest.mark.parametrize("args, message", [
    (["plant=twolink", "--at", "1,2"], "--at: must be 4 finite numbers (the state q_1, q_2, "
                                       "qdot_1, qdot_2), got '1,2'"),
    (["plant=twolink", "--at", "0,0,1,0"], "--at: no input holds the state [0.0, 0.0, 1.0, "
                                           "0.0] at rest"),
    (["--design", "nowhere"], "--design: nowhere"),
    (["--design", "d", "plant=f16"], "--design: the design names its plant and operating "
                                     "point"),
])
def test_refusals_are_one_line_with_exit_2(tmp_path, args, message):
    result = nnfb("analyze", *args, cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"nnfb: error: {message}"), result.stderr
    assert not (tmp_path / "outputs").exists()
