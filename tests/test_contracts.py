"""The engine's contracts: metrics at the integrator's rate, sampled-data controllers, declared
outputs and the refusals that follow from them."""

import json
import re

import numpy as np
import pytest
from conftest import nnfb

from nnfbctl.commands.runner import run_simulation
from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.record.diagnostics import add_pe_level
from nnfbctl.record.metrics import compute_metrics

SHORT = ["sim.t_final=1", "record.final_window=0.4", "record.pe_window=0.3",
         "sim.progress=false"]


def metrics_of(*overrides):
    setup = build(compose([*SHORT, *overrides]))
    traj = add_pe_level(run_simulation(setup), setup.record["pe_window"])
    metrics = compute_metrics(traj, setup.record["final_window"])
    return {k: v for k, v in metrics.items() if not k.endswith("_seconds")}, traj


@pytest.mark.parametrize("overrides", [
    ["controller=pd"],
    ["controller=nn", "world.noise.q=1e-3"],
    ["experiment=adaptive_masses"],  # estimates, Lyapunov function, PE level
    ["controller=adaptive_ct"],  # adapts on the acceleration, a box after every step
    ["controller=pd", "controller.sample_period=0.01"],
    ["controller=nn", "sim=adaptive"],
])
def test_metrics_do_not_depend_on_the_logging_rate(overrides):
    every_step, _ = metrics_of(*overrides, "record.every=1")
    every_ten, _ = metrics_of(*overrides, "record.every=10")
    assert every_step.keys() == every_ten.keys()
    for key, value in every_step.items():
        if isinstance(value, float):
            assert every_ten[key] == pytest.approx(value, rel=1e-12, abs=1e-14), key
        else:
            assert every_ten[key] == value, key


def test_metrics_are_the_mean_over_the_grid():
    """rms over all grid points t_k = k dt, k = 0..n_steps, against the logged series at every
    step; the final window holds the grid points with t_k >= t_final - final_window."""
    metrics, traj = metrics_of("controller=pd", "record.every=1")
    assert traj.n_samples == 1001
    e = traj["e"]
    final = traj.t >= 1.0 - 0.4 - 1e-12
    assert metrics["rms_e_2"] == pytest.approx(np.sqrt(np.mean(e[:, 1] ** 2)), rel=1e-12)
    assert metrics["rms_e_final"] == pytest.approx(np.sqrt(np.mean(e[final] ** 2)), rel=1e-12)
    assert metrics["max_abs_e_final_1"] == pytest.approx(np.abs(e[final, 0]).max(), rel=1e-12)


def sampled(*overrides, controller="pd"):
    setup = build(compose([f"controller={controller}", "sim.t_final=0.5", "record.every=1",
                           "sim.progress=false", *overrides]))
    return setup, run_simulation(setup)


def test_zero_order_hold_applies_the_law_at_the_sample_instants():
    setup, traj = sampled("controller.sample_period=0.01")
    tau, r = traj["tau"], traj["r"]
    Kv = np.asarray(setup.controller.Kv)
    samples = np.arange(0, traj.n_samples, 10)
    # at a sample instant the applied input is the law at the state there, tau = Kv r ...
    np.testing.assert_allclose(tau[samples], r[samples] @ Kv.T, rtol=1e-12, atol=1e-12)
    # ... and it is held until the next one
    held = np.repeat(tau[samples], 10, axis=0)[: traj.n_samples]
    np.testing.assert_array_equal(tau, held)
    assert not np.allclose(tau[1:10], r[1:10] @ Kv.T)


def test_one_sample_delay_applies_each_input_a_sample_later():
    _, plain = sampled("controller.sample_period=0.01")
    setup, delayed = sampled("controller.sample_period=0.01", "controller.sample_delay=true")
    Kv = np.asarray(setup.controller.Kv)
    np.testing.assert_array_equal(delayed["tau"][:10], 0.0)
    samples = np.arange(10, delayed.n_samples, 10)
    np.testing.assert_allclose(delayed["tau"][samples], delayed["r"][samples - 10] @ Kv.T,
                               rtol=1e-12, atol=1e-12)
    assert not np.allclose(delayed["q"], plain["q"])


def test_discrete_state_changes_only_at_the_sample_instants():
    """The estimates are updated at each sample instant, from the state there: the logged
    estimate (the state at the start of each step) changes right after the instants only."""
    _, traj = sampled("experiment=adaptive_masses", "sim.t_final=0.5",
                      "controller.sample_period=0.005", controller="slotine_li")
    m1 = traj["m1_hat"]
    changes = np.flatnonzero(np.diff(m1)) + 1
    assert len(changes) > 10 and np.all(changes % 5 == 1)


def test_fast_sampling_approaches_the_continuous_loop():
    def rms(*overrides):
        return metrics_of("controller=nn", *overrides)[0]["rms_e"]

    continuous = rms()
    assert rms("controller.sample_period=0.001") == pytest.approx(continuous, rel=2e-2)
    assert rms("controller.sample_period=0.05") > 1.2 * continuous


@pytest.mark.parametrize("overrides, message", [
    (["controller.sample_period=0.0015"], "controller.sample_period: must be a whole multiple "
                                          "of sim.dt=0.001"),
    (["controller.sample_period=-0.01"], "controller.sample_period: must be > 0"),
    (["controller.sample_delay=true"], "controller.sample_delay: needs controller.sample_period"),
    (["controller.sample_period=0.01", "sim=adaptive"], "controller.sample_period: a sampled-"
                                                        "data controller needs a fixed-step"),
    (["world.measured=[q]"], "controller: PD needs the measured output(s) qdot, which this plant "
                             "does not measure"),
    (["+world.noise.i=0.1"], "world.noise.i: the plant has no output 'i'"),
    (["world.payload_mass=1", "plant=linear2"], "world.payload_mass: this plant has no payload"),
    (["actuator=saturation", "actuator.u_max=0"], "actuator.u_max: must be > 0"),
    (["actuator=saturation", "actuator.u_max=[1,2,3]"], "actuator.u_max: must be a number or a "
                                                        "list of 2"),
])
def test_contract_refusals(overrides, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        build(compose(["controller=pd", *overrides]))


def test_saturation_limits_the_applied_input_and_logs_it():
    setup = build(compose(["controller=pd", "actuator=saturation", "actuator.u_max=[30,10]",
                           "sim.t_final=0.5", "record.every=1", "sim.progress=false"]))
    traj = run_simulation(setup)
    tau, applied = traj["tau"], traj["actuator_out"]
    assert traj.roles["actuator_out"] == "actuator"
    np.testing.assert_array_equal(applied, np.clip(tau, [-30, -10], [30, 10]))
    assert np.abs(tau[:, 0]).max() > 30 and np.abs(applied).max(axis=0).tolist() == [30, 10]
    unsaturated = run_simulation(build(compose(["controller=pd", "sim.t_final=0.5",
                                                "record.every=1", "sim.progress=false"])))
    assert not np.allclose(traj["q"], unsaturated["q"])


def test_sampled_sweep_is_batched_and_equals_the_basic_launcher(tmp_path):
    args = ["-m", "controller=pd", "controller.sample_period=0.01,0.02", "sim.t_final=0.3",
            "record.sinks=[metrics]"]
    for launcher in ("batched", "basic"):
        result = nnfb("run", *args, f"hydra/launcher={launcher}",
                      f"hydra.sweep.dir={launcher}", cwd=tmp_path)
        assert result.returncode == 0, result.stderr
    for member in ("0", "1"):
        a, b = (json.loads((tmp_path / launcher / member / "metrics.json").read_text())
                for launcher in ("batched", "basic"))
        assert a["rms_e"] == pytest.approx(b["rms_e"], rel=1e-10)
