"""``method=ghjb`` and ``method=pi_constrained`` (nnfbctl/design/methods/ghjb.py): policy
iteration on the GHJB with a polynomial value function, and its constrained-input case
(Abu-Khalaf and Lewis 2005; 001's example on ``constrained_linear``): the input cost, the
failures and refusals. Their claims (the known optimal value, CARE on a linear plant; the
constrained case's cost, bound, region of attraction and a state the saturated LQR loses) are
declared in ``nnfbctl/evidence/claims/designs.py`` (``ghjb_known_value``, ``pi_constrained``)."""

import json

import jax.numpy as jnp
import numpy as np
import pytest
from conftest import nnfb
from scipy.integrate import quad

from nnfbctl.design.app import compute_design
from nnfbctl.design.method import DesignFailed
from nnfbctl.design.value_equation import input_cost
from nnfbctl.kernel.errors import ConfigError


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
