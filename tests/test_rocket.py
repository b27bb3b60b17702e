"""``plant=rocket`` (001's rocket orbit injection, Bryson and Ho's constant-thrust model): the
right-hand side against a NumPy transcription, Kepler's invariants without thrust, a circular
orbit that stays circular, the mass flow, and the refused settings."""

import numpy as np
import pytest
from conftest import nnfb

from nnfbctl.commands.runner import run_simulation
from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.kernel.errors import ConfigError


def rocket(*overrides, controller="none"):
    return build(compose(["plant=rocket", f"controller={controller}", *overrides]),
                 {"plant": "rocket", "controller": controller})


def coast(*overrides, t_final, dt=1e-3):
    """A run without thrust (``F = 0``, no propellant flow)."""
    setup = rocket("plant.F=0", "plant.mdot=0", f"sim.t_final={t_final}", f"sim.dt={dt}",
                   "record.every=10", *overrides)
    traj = run_simulation(setup)
    assert traj.status == "ok"
    return traj


def rate_numpy(x, phi, mu, F, mdot):
    r, w, v, m = x
    return np.array([w, v**2 / r - mu / r**2 + F / m * np.sin(phi),
                     -w * v / r + F / m * np.cos(phi), -mdot])


def test_rate_is_the_orbit_equations_at_random_states():
    mu, F, mdot = 1.3, 0.2, 0.05
    plant = rocket(f"plant.mu={mu}", f"plant.F={F}", f"plant.mdot={mdot}").plant
    rng = np.random.default_rng(11)
    for _ in range(20):
        x = np.array([rng.uniform(0.5, 3), rng.uniform(-1, 1), rng.uniform(0.2, 2),
                      rng.uniform(0.3, 1)])
        phi = rng.uniform(-np.pi, np.pi)
        np.testing.assert_allclose(plant.dynamics(0.0, x, np.array([phi])),
                                   rate_numpy(x, phi, mu, F, mdot), rtol=1e-13, atol=1e-14)


def test_without_thrust_energy_and_angular_momentum_are_conserved_over_orbits():
    """An eccentric Kepler orbit (r from about 0.97 to 2.9, period about 15.4) over three
    periods: the energy (w^2 + v^2)/2 - mu/r and r v stay at their initial values to 1e-9."""
    traj = coast("plant.v0=1.2", "plant.w0=0.1", t_final=46.0)
    r, w, v = traj["r"][:, 0], traj["w"][:, 0], traj["v"][:, 0]
    energy = (w**2 + v**2) / 2 - 1 / r
    assert r.max() - r.min() > 1.5  # eccentric, and the run covers whole orbits
    assert np.sum(np.diff(np.sign(w)) != 0) >= 5  # 3 periods: 6 apsides
    np.testing.assert_allclose(energy, energy[0], atol=1e-9)
    np.testing.assert_allclose(r * v, r[0] * v[0], atol=1e-9)
    np.testing.assert_allclose(traj["energy"], energy, rtol=1e-12)  # the logged invariants
    np.testing.assert_allclose(traj["angular_momentum"], r * v, rtol=1e-12)


def test_the_circular_orbit_stays_circular():
    """From r0 = 2 at the circular speed sqrt(mu / r0) (mu = 1.5; v0 null), four periods
    2 pi sqrt(r0^3 / mu): r and v stay constant and w at 0, to 1e-10."""
    period = 2 * np.pi * np.sqrt(2.0**3 / 1.5)
    traj = coast("plant.r0=2", "plant.mu=1.5", t_final=round(4 * period, 2))
    np.testing.assert_allclose(traj["r"], 2.0, atol=1e-10)
    np.testing.assert_allclose(traj["v"], np.sqrt(1.5 / 2.0), atol=1e-10)
    np.testing.assert_allclose(traj["w"], 0.0, atol=1e-10)
    np.testing.assert_allclose(traj["circular_speed_error"], 0.0, atol=1e-10)


def test_under_thrust_the_mass_falls_at_the_propellant_flow():
    """m(t) = m0 - mdot t along a run at a constant thrust angle, and the thrust raises the
    orbit's energy."""
    setup = rocket("plant.m0=2", "plant.mdot=0.1", "sim.t_final=5", "controller.input=0.3")
    traj = run_simulation(setup)
    np.testing.assert_allclose(traj["m"][:, 0], 2.0 - 0.1 * traj.t, rtol=1e-13, atol=1e-13)
    assert np.all(traj["phi"] == 0.3)
    assert np.all(np.diff(traj["energy"]) > 0)


@pytest.mark.parametrize("overrides, message", [
    (["plant.mu=0"], "plant.mu: must be > 0, got 0"),
    (["plant.r0=-1"], "plant.r0: must be > 0, got -1"),
    (["plant.m0=0"], "plant.m0: must be > 0, got 0"),
    (["plant.F=-0.1"], "plant.F: must be >= 0, got -0.1"),
    (["plant.mdot=-1"], "plant.mdot: must be >= 0, got -1"),
    (["plant.v0=[1,2]"], "plant.v0: must be a number or null (circular), got [1, 2]"),
    (["sim.t_final=20"], "sim.t_final: must be below m0 / mdot = 13.35, when the rocket's mass "
                         "m0 - mdot t reaches 0, got 20"),
])
def test_bad_settings_refused_naming_the_key(overrides, message):
    with pytest.raises(ConfigError) as refused:
        rocket(*overrides)
    assert str(refused.value).startswith(message) and "\n" not in str(refused.value)


def test_tracking_controllers_are_refused():
    with pytest.raises(ConfigError) as refused:
        rocket(controller="pd")
    message = "controller: pd needs the measured output(s) q, qdot"
    assert str(refused.value).startswith(message) and "\n" not in str(refused.value)


def test_without_propellant_flow_any_horizon_runs():
    rocket("plant.mdot=0", "sim.t_final=100")


def test_cli_refuses_a_horizon_past_burnout(tmp_path):
    result = nnfb("run", "plant=rocket", "controller=none", "plant.m0=0.5", "sim.t_final=7",
                  cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == ("nnfb: error: sim.t_final: must be below m0 / mdot = "
                                     "6.676, when the rocket's mass m0 - mdot t reaches 0, got 7")
    assert not (tmp_path / "outputs").exists()
