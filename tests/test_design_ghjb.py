"""``method=ghjb`` and ``method=pi_constrained`` (nnfbctl/design/methods/ghjb.py): policy
iteration on the GHJB with a polynomial value function, and its constrained-input case (Abu-Khalaf
and Lewis 2005; 001's example on ``constrained_linear``)."""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import nnfb
from scipy.integrate import quad
from scipy.linalg import solve_continuous_are

from nnfbctl.design.app import compute_design
from nnfbctl.design.method import DesignFailed
from nnfbctl.design.value_equation import input_cost
from nnfbctl.errors import ConfigError

# a state the designed controller brings to the origin and the LQR with saturation does not
# (on the x1 axis their regions end near 0.92 and 0.69)
BEYOND_LQR = [0.8, 0.0]


def designed(method, plant, **settings):
    """``(plant, Design, rows)`` of ``nnfb design method=METHOD plant=PLANT method.KEY=...``."""
    return compute_design(f"method={method}", f"plant={plant}",
                          *(f"method.{k}={v}" for k, v in settings.items()))


@pytest.mark.parametrize("u, u_max", [(0.3, 1.0), (-0.9, 1.0), (1.0, 1.0), (-1.7, 2.0)])
def test_constrained_input_cost_is_its_integral(u, u_max):
    """``2 int_0^u u_max atanh(v / u_max) R dv`` by quadrature (R = 3), at the bound too."""
    integral, _ = quad(lambda v: 2 * u_max * np.arctanh(v / u_max) * 3.0, 0.0, u)
    cost = input_cost(jnp.array([u]), 3.0 * jnp.eye(1), jnp.array([u_max]))
    np.testing.assert_allclose(float(cost), integral, rtol=1e-8)


def test_ghjb_recovers_the_known_optimal_value_of_a_nonlinear_plant():
    """Nevistic and Primbs's converse-HJB example (Vrabie and Lewis 2009): from the LQR of the
    linearization, the weights of ``x1^2, x1 x2, x2^2`` converge to ``V* = x1^2/2 + x2^2``
    within 1e-6, and the designed control is ``u* = -(cos 2x1 + 2) x2`` within 1e-6."""
    plant, design, rows = designed("ghjb", "nevistic_primbs", roa_points=0)
    assert design.converged
    np.testing.assert_allclose(design.result["weights"], [0.5, 0.0, 1.0], atol=1e-6)
    states = jax.random.uniform(jax.random.PRNGKey(0), (50, 2), minval=-2.0, maxval=2.0)
    u = jax.vmap(lambda x: design.policy.control(plant, x))(states)[:, 0]
    np.testing.assert_allclose(u, -(jnp.cos(2 * states[:, 0]) + 2) * states[:, 1], atol=1e-6)
    assert rows[0]["residual"] > 1e-2 > 1e-10 > rows[-1]["residual"]  # LQR is not u*


def test_ghjb_on_a_linear_plant_is_kleinmans_iteration():
    """With the quadratic basis on ``x' = A x + B u`` the GHJB is the Lyapunov equation: the
    weights are scipy's CARE solution ``(P11, 2 P12, P22)`` within 1e-8."""
    plant, design, _ = designed("ghjb", "linear", roa_points=0, Q="[1.0,2.0]", R=0.5)
    P = solve_continuous_are(np.asarray(plant.A), np.asarray(plant.B), np.diag([1.0, 2.0]),
                             0.5 * np.eye(1))
    np.testing.assert_allclose(design.result["weights"], [P[0, 0], 2 * P[0, 1], P[1, 1]],
                               atol=1e-8)


def test_ghjb_stops_on_a_non_stabilizing_initial_gain():
    with pytest.raises(DesignFailed, match="method.K0: A - B K0 is not stable"):
        designed("ghjb", "nevistic_primbs", K0="[0.0,0.0]", roa_points=0)


def test_ghjb_stops_on_a_value_that_is_not_positive():
    """A basis of linear terms cannot hold a positive definite value: the design stops."""
    with pytest.raises(DesignFailed, match="method.mesh_bounds: the value of policy 0 is not "
                                           "positive on the mesh"):
        designed("ghjb", "nevistic_primbs", degrees="[1]", roa_points=0)


@pytest.mark.parametrize("method, plant, message", [
    ("ghjb", "constrained_linear", "plant: the plant bounds its inputs"),
    ("pi_constrained", "linear", "plant: pi_constrained designs for a plant with bounded inputs"),
    ("ghjb", "twolink", "plant: ghjb designs for a continuous-time input-affine plant"),
    ("ghjb", "volterra", "plant: ghjb designs for a continuous-time input-affine plant"),
])
def test_refused_plants(method, plant, message):
    with pytest.raises(ConfigError, match=f"^{message}"):
        designed(method, plant)


@pytest.mark.slow
@pytest.mark.parametrize("roa_points", [
    31, pytest.param(None, marks=pytest.mark.full(
        "the default 61 x 61 grid of the region of attraction (3 s of the design, 13 s of "
        "simulated initial states at the suite's XLA level): make test estimates it on 31 x 31"))])
def test_pi_constrained_cost_does_not_increase_and_the_region_grows(roa_points):
    """001's example with its defaults (V15, the saturated LQR to start): the mean value over
    the mesh decreases by more than 0.1 % in all and never rises by more than 0.1 % of the
    first (the least-squares iterates are monotone up to their residual); the design converges;
    its region of attraction is at least 20 % larger than the saturated LQR's (1.33 times on
    31 x 31 points and on the default 61 x 61)."""
    grid = {} if roa_points is None else {"roa_points": roa_points}
    _, design, rows = designed("pi_constrained", "constrained_linear", **grid)
    cost = np.array([row["cost"] for row in rows])
    assert design.converged and len(cost) >= 3
    assert (np.diff(cost) <= 1e-3 * cost[0]).all(), cost
    assert cost[-1] < (1 - 1e-3) * cost[0]
    summary = design.summary
    assert summary["roa_area"] > 1.2 * summary["roa_area_initial"] > 0


def test_pi_constrained_control_respects_the_bound_where_the_unbounded_one_does_not():
    """``|u| <= 1`` everywhere in ``|x_i| <= 3``, where ``-R^-1 g^T grad V / 2`` (the control
    without the bound, of the same value) exceeds 10."""
    plant, design, _ = designed("pi_constrained", "constrained_linear", roa_points=0)
    states = jnp.stack(jnp.meshgrid(*[jnp.linspace(-3, 3, 61)] * 2), -1).reshape(-1, 2)
    policy = design.policy
    u = jax.vmap(lambda x: policy.control(plant, x))(states)
    unbounded = jax.vmap(lambda x: -0.5 * plant.B.T @ policy.gradient(x))(states)
    assert float(jnp.abs(u).max()) <= 1.0
    assert float(jnp.abs(unbounded).max()) > 10.0


def final_state(run_folder):
    table = pq.read_table(run_folder / "timeseries.parquet").to_pandas()
    return table[["x_1", "x_2"]].to_numpy()[-1], table["u_1"].abs().max()


@pytest.mark.slow
def test_designed_controller_stabilizes_a_state_the_saturated_lqr_does_not(tmp_path):
    """From ``x0 = (0.8, 0)`` the designed controller (``nnfb run ... controller=designed``)
    reaches ``|x| < 1e-3`` within 30 s with ``|u| <= 1`` on the whole run, while the LQR gain
    (``method=kleinman``, equal to the design's initial gain to 1e-8) saturated by the plant
    diverges."""
    designs = {"pi": ["method=pi_constrained", "method.roa_points=0"],
               "lqr": ["method=kleinman", "method.K0=[[0.0,-3.0]]"]}
    for name, args in designs.items():
        done = nnfb("design", "plant=constrained_linear", *args, f"hydra.run.dir={name}",
                    cwd=tmp_path)
        assert done.returncode == 0, done.stderr
    K0 = json.loads((tmp_path / "pi" / "design.json").read_text())["result"]["K0"]
    K = json.loads((tmp_path / "lqr" / "design.json").read_text())["result"]["K"]
    np.testing.assert_allclose(K, K0, atol=1e-8)
    outcome = {}
    for name in designs:
        done = nnfb("run", "plant=constrained_linear", "controller=designed",
                    f"controller.design={name}", f"plant.x0=[{BEYOND_LQR[0]},{BEYOND_LQR[1]}]",
                    "sim.t_final=30", f"hydra.run.dir=run_{name}", cwd=tmp_path)
        status = json.loads((tmp_path / f"run_{name}" / "metrics.json").read_text())["status"]
        outcome[name] = (status, done.returncode)
    assert outcome == {"pi": ("ok", 0), "lqr": ("diverged", 3)}  # 3: a run that diverged
    x_final, u_peak = final_state(tmp_path / "run_pi")
    assert np.linalg.norm(x_final) < 1e-3 and u_peak <= 1.0


def test_singular_least_squares_fails_the_design_folder(tmp_path):
    """A mesh of 2 x 2 states for the 15 weights of V15: one line naming method.mesh_points,
    exit 1, the folder marked failed."""
    done = nnfb("design", "method=pi_constrained", "plant=constrained_linear",
                "method.mesh_points=2", "method.roa_points=0", "hydra.run.dir=bad",
                cwd=tmp_path)
    assert done.returncode == 1
    errors = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(errors) == 1 and errors[0].startswith(
        "nnfb: error: method.mesh_points: the least squares for the 15 weights is singular")
    document = json.loads((tmp_path / "bad" / "design.json").read_text())
    assert document["status"] == "failed" and "singular" in document["error"]
