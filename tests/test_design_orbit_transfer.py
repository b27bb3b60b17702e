"""``nnfb design method=orbit_transfer plant=rocket``: the costate equations against the gradient of
the Hamiltonian written with the plant's own rate, the published optimum of Bryson and Ho reached by
the shooting and by the program played back with ``nnfb run`` (the claim ``orbit_transfer`` of
``nnfbctl/evidence/claims/designs.py``; here the design folder plays back as the claim's program),
and the failures."""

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
def test_the_design_folder_plays_back_as_the_claims_program(tmp_path):
    """``nnfb design`` writes the converged shooting (its iterations, the command that plays it
    back); ``nnfb run controller=designed`` of that folder is the program the claim
    ``orbit_transfer`` runs in-process (``nnfbctl/evidence/claims/designs.py``: Bryson and Ho's
    radius, a circular orbit, tangential thrust escaping), sample for sample."""
    from nnfbctl.evidence import claims

    folder, result = design_folder(tmp_path)
    document = json.loads((folder / "design.json").read_text())
    assert document["status"] == "converged"
    rows = pd.read_parquet(folder / "iterations.parquet")
    assert len(rows) == document["iterations"] >= 2
    assert "controller=designed controller.design=d sim.t_final=3.32" in (
        result.stdout + result.stderr)
    design, _, runs = claims.orbit_transfer()
    assert document["summary"]["r_final"] == pytest.approx(design.summary["r_final"], abs=1e-12)

    run = nnfb("run", "plant=rocket", "controller=designed", "controller.design=d",
               "sim.t_final=3.32", "record.every=1", "hydra.run.dir=run", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    series = pd.read_parquet(tmp_path / "run" / "timeseries.parquet")
    optimal = runs["optimal"]
    assert series["t"].iloc[-1] == pytest.approx(3.32)
    for name in ("r", "w", "v", "phi"):
        np.testing.assert_allclose(series[f"{name}_1"], optimal[name][:, 0], rtol=1e-12,
                                   atol=1e-12)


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
