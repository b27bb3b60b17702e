"""``nnfb design method=orbit_transfer plant=rocket``: the costate equations against the
gradient of the Hamiltonian written with the plant's own rate, the published optimum of Bryson
and Ho (r(t_f) = 1.525) reached by the shooting and by the program played back with
``nnfb run``, the naive tangential-thrust law for comparison, and the failures."""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
import pytest
from conftest import nnfb

from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.design.methods.orbit_transfer import costate_rate, steering
from nnfbctl.runner import run_simulation

BRYSON_HO_RADIUS = 1.525  # the optimum reported for Bryson & Ho 1975, pp. 66-69 (three decimals)


def test_costate_equations_are_minus_the_gradient_of_the_hamiltonian():
    """``lam' = -dH/d(r, w, v)`` with ``H = lam^T f(x, phi)``, ``f`` the plant's rate (jax.grad,
    at random states and costates), and the steering maximizes ``H`` over ``phi``."""
    plant = build(compose(["plant=rocket", "controller=none", "plant.mu=1.7"])).plant
    rng = np.random.default_rng(5)
    for _ in range(10):
        x = jnp.asarray([rng.uniform(0.5, 3), rng.uniform(-1, 1), rng.uniform(0.2, 2),
                         rng.uniform(0.3, 1)])
        lam = jnp.asarray(rng.normal(size=3))

        def hamiltonian(state, phi, x=x, lam=lam):
            return lam @ plant.rate(0.0, jnp.concatenate([state, x[3:]]), phi[None])[:3]

        phi = steering(lam)
        np.testing.assert_allclose(costate_rate(plant.mu, x, lam),
                                   -jax.grad(hamiltonian)(x[:3], phi), rtol=1e-12, atol=1e-12)
        angles = jnp.linspace(-np.pi, np.pi, 721)
        others = jax.vmap(lambda a, x=x: hamiltonian(x[:3], a))(angles)
        assert hamiltonian(x[:3], phi) >= others.max() - 1e-12


def design_folder(tmp_path, *overrides, code=0):
    result = nnfb("design", "method=orbit_transfer", "plant=rocket", *overrides,
                  "hydra.run.dir=d", cwd=tmp_path)
    assert result.returncode == code, result.stderr
    return tmp_path / "d", result


@pytest.mark.slow
def test_the_optimal_program_reaches_the_published_radius_and_beats_tangential_thrust(tmp_path):
    """The shooting meets the terminal conditions to 1e-6 and ends at Bryson and Ho's radius
    (within 1e-3; it finds 1.52528); ``nnfb run`` of the program ends at the same radius to
    1e-4 on a circular orbit. Thrusting tangentially (phi = 0) for the same time ends instead
    at r = 1.95 with w = 0.59 and positive energy: on an escape trajectory, not a circular
    orbit."""
    folder, result = design_folder(tmp_path)
    document = json.loads((folder / "design.json").read_text())
    summary = document["summary"]
    assert document["status"] == "converged"
    assert abs(summary["r_final"] - BRYSON_HO_RADIUS) < 1e-3
    assert abs(summary["w_final"]) < 1e-6 and abs(summary["circular_speed_error"]) < 1e-6
    rows = pd.read_parquet(folder / "iterations.parquet")
    assert len(rows) == document["iterations"] >= 2 and rows["residual"].iloc[-1] < 1e-9
    assert "controller=designed controller.design=d sim.t_final=3.32" in (
        result.stdout + result.stderr)

    run = nnfb("run", "plant=rocket", "controller=designed", "controller.design=d",
               "sim.t_final=3.32", "record.every=1", "hydra.run.dir=run", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    series = pd.read_parquet(tmp_path / "run" / "timeseries.parquet")
    final = series.iloc[-1]
    assert final["t"] == pytest.approx(3.32)
    assert abs(final["r_1"] - summary["r_final"]) < 1e-4
    assert abs(final["w_1"]) < 1e-4 and abs(final["circular_speed_error"]) < 1e-4
    np.testing.assert_allclose(series["phi_1"].iloc[0], document["result"]["phi"][0])

    naive = run_simulation(build(compose(["plant=rocket", "controller=none",
                                          "sim.t_final=3.32"])))
    r, w = naive["r"][-1, 0], naive["w"][-1, 0]
    assert r > summary["r_final"] + 0.4 and w > 0.5 and naive["energy"][-1] > 0


@pytest.mark.parametrize("overrides, message", [
    (("method.costate0=[1,-0.5,1]",), "method.costate0: "),
    (("method.max_iterations=2",), "method.max_iterations: Newton's method did not converge "
                                   "in 2 iterations"),
])
def test_a_shooting_that_fails_leaves_a_failed_folder(tmp_path, overrides, message):
    folder, result = design_folder(tmp_path, *overrides, code=1)
    assert result.stderr.startswith(f"nnfb: error: {message}"), result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert json.loads((folder / "design.json").read_text())["status"] == "failed"


@pytest.mark.parametrize("overrides, message", [
    (("plant=linear",), "plant: orbit_transfer designs for plant=rocket, got LinearPlant"),
    (("plant=rocket", "plant.F=0"), "plant: orbit_transfer needs thrust to steer"),
    (("plant=rocket", "method.t_final=20"),
     "method.t_final: must be below m0 / mdot = 13.35, when the rocket's mass"),
    (("plant=rocket", "method.costate0=[1,0,0]"),
     "method.costate0: lam_w and lam_v must not both be 0"),
    (("plant=rocket", "method.steps=5"),
     "method.steps: must be an integer from 10 to 1000000, got 5"),
])
def test_refused_settings_leave_nothing(tmp_path, overrides, message):
    result = nnfb("design", "method=orbit_transfer", *overrides, "hydra.run.dir=d",
                  cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"nnfb: error: {message}"), lines
    assert not (tmp_path / "d").exists()
