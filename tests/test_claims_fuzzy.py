"""Fuzzy and neuro-fuzzy controllers (CATALOG 3.4 ``fuzzy``, ``fuzzy_elastic``, ``anfis``,
the fuzzy-logic critic; issue 13 parts 1-4): the claims on simulated data with their
thresholds, the shared fuzzy pieces against independent formulas, and their refusals."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import nnfb
from test_reliability_input import assert_refused

from nnfbctl import claims
from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.errors import ConfigError
from nnfbctl.fuzzy_systems.membership import bell, elastic, gaussian
from nnfbctl.fuzzy_systems.rules import RuleGrid


def rms(x):
    """RMS over samples and joints."""
    return float(np.sqrt(np.mean(np.square(x))))


def window(traj, name, start, stop=np.inf):
    return traj[name][(traj.t >= start) & (traj.t < stop)]


# --- the shared pieces ---------------------------------------------------------------------

def test_membership_functions_match_their_formulas():
    z = np.array([0.3, -1.2])
    a, b, c = np.array([[0.7, 2.0]] * 2), np.array([[0.0, 0.5]] * 2), np.array([[1.5, 0.4]] * 2)
    d = z[:, None] - b
    np.testing.assert_allclose(gaussian(z, a, b), np.exp(-(a * d) ** 2), rtol=1e-14)
    np.testing.assert_allclose(
        elastic(z, a, b, c), (np.cos(a * d) ** 2 / (1 + (a * d) ** 2)) ** (c**2), rtol=1e-12)
    np.testing.assert_allclose(bell(z, a, c, b), 1 / (1 + np.abs(d / a) ** (2 * c)), rtol=1e-12)


def test_elastic_and_bell_derivatives_stay_finite_where_the_base_vanishes():
    """At a zero of cos^2 (elastic) and at a bell's centre the power's derivatives are finite."""
    a = jnp.array([[jnp.pi / 2]])
    grads = jax.grad(lambda p: jnp.sum(elastic(jnp.array([1.0]), *p)))(
        (a, jnp.zeros((1, 1)), jnp.ones((1, 1))))
    grads += jax.grad(lambda p: jnp.sum(bell(jnp.array([0.2]), *p)))(
        (jnp.ones((1, 1)), 2 * jnp.ones((1, 1)), jnp.full((1, 1), 0.2)))
    assert all(np.all(np.isfinite(g)) for g in grads)


def test_rule_grid_basis_is_the_normalized_product_of_every_inputs_sets():
    grid, params = RuleGrid.create("rules", {"q": {"sets": 3, "range": [-1, 1]},
                                             "qdot": {"sets": 2, "range": [-2, 2]}}, 2,
                                   "gaussian")
    assert grid.n_rules == 3**2 * 2**2
    inputs = {"q": jnp.array([0.2, -0.7]), "qdot": jnp.array([1.1, 0.3])}
    Phi = np.asarray(grid.basis(inputs, params))
    mu = [np.exp(-(params["a"][s][j] * (float(inputs[s][j]) - params["b"][s][j])) ** 2)
          for s in ("q", "qdot") for j in range(2)]
    strength = np.einsum("i,j,k,l->ijkl", *mu).reshape(-1)
    np.testing.assert_allclose(Phi, strength / strength.sum(), rtol=1e-12)
    assert Phi.sum() == pytest.approx(1.0)


# --- claims --------------------------------------------------------------------------------

@pytest.mark.slow
def test_fuzzy_error_several_times_smaller_than_pd_with_the_same_gains():
    """001 adaptive fuzzy controller, experiment ``fuzzy_vs_pd`` (Kv = 20, Lam = 5, Lewis's
    reference, 20 s): the per-joint RMS error over the final 5 s is at least 5x smaller than
    PD's with the same gains."""
    final = {c: np.sqrt(np.mean(np.square(window(
        claims.experiment("fuzzy_vs_pd", f"controller={c}")[1], "e", 15.0)), axis=0))
        for c in ("fuzzy", "pd")}
    assert np.all(final["pd"] >= 5 * final["fuzzy"]), final


@pytest.mark.slow
def test_fuzzy_membership_parameters_stay_bounded():
    """The sets of ``fuzzy_vs_pd``'s fuzzy controller: widths positive and within
    ``[w0 / bound_ratio, w0 bound_ratio]`` (w0 = the grid's spacing, 1.5), and the sets did
    move (so the bound is exercised by tuning, not by idleness); the norm of the centres stays
    within 1.5x its initial value, the width parameters' within bound_ratio times theirs."""
    setup, traj = claims.experiment("fuzzy_vs_pd", "controller=fuzzy")
    ratio = setup.controller.bound_ratio
    assert traj["width_min"].min() >= 1.5 / ratio - 1e-12
    assert traj["width_max"].max() <= 1.5 * ratio + 1e-12
    assert traj["width_min"].min() < 0.9 * 1.5 or traj["width_max"].max() > 1.1 * 1.5
    b0 = np.sqrt(2 * 2 * np.sum(np.linspace(-1.5, 1.5, 3) ** 2))  # 2 signals x 2 joints
    assert traj["membership_b_norm"][0] == pytest.approx(b0)
    assert traj["membership_b_norm"].max() <= 1.5 * b0
    assert traj["membership_a_norm"].max() <= ratio * traj["membership_a_norm"][0]
    assert np.all(np.isfinite(traj["W_norm"]))


@pytest.mark.slow
def test_elastic_fuzzy_at_least_as_good_as_gaussian_fuzzy():
    """000 elastic fuzzy logic control, experiment ``fuzzy_elastic_vs_fuzzy``: same grid, gains
    and task; RMS error (both joints) over 5-20 s, after the first 5 s of learning, no larger
    than the Gaussian controller's (tolerance 1.0x); the elasticities stay within their box."""
    runs = {c: claims.experiment("fuzzy_elastic_vs_fuzzy", f"controller={c}")
            for c in ("fuzzy_elastic", "fuzzy")}
    after = {c: rms(window(traj, "e", 5.0)) for c, (_, traj) in runs.items()}
    assert after["fuzzy_elastic"] <= 1.0 * after["fuzzy"], after
    setup, traj = runs["fuzzy_elastic"]
    c_norm = traj["membership_c_norm"]
    assert c_norm.max() <= setup.controller.bound_ratio * c_norm[0]
    assert c_norm.min() >= c_norm[0] / setup.controller.bound_ratio


@pytest.mark.slow
def test_anfis_recovers_from_the_load_change_that_computed_torque_does_not():
    """004 sudden load change, experiment ``anfis_load_change`` (2 kg added to link 2 at 10 s,
    25 s): the change disturbs ANFIS (RMS over 10-12 s above 1.2x its 5-10 s RMS); over
    20-25 s ANFIS is back within 2x its pre-change (5-10 s) RMS, while computed torque with the
    pre-change model, exact before the change (RMS < 1e-6), keeps an RMS at least 5x ANFIS's."""
    anfis = claims.experiment("anfis_load_change", "controller=anfis")[1]
    ct = claims.experiment("anfis_load_change", "controller=ct")[1]
    before, hit, after = (rms(window(anfis, "e", a, b)) for a, b in ((5, 10), (10, 12), (20, 25)))
    assert hit > 1.2 * before, (before, hit)
    assert after <= 2.0 * before, (before, after)
    assert rms(window(ct, "e", 5, 10)) < 1e-6
    assert rms(window(ct, "e", 20, 25)) >= 5 * after, (rms(window(ct, "e", 20, 25)), after)


@pytest.mark.slow
def test_fuzzy_critic_error_bounded_and_shrinking_after_the_transient():
    """001 fuzzy-logic critic, experiment ``fuzzy_critic_learning`` (20 s): |e| never above its
    initial 1 rad and below 0.25 rad after 5 s, the RMS error over 15-20 s at least 2x smaller
    than over 0-5 s; the critic's output R is logged, nonzero and bounded by its reinforcement
    plus what W1 adds."""
    _, traj = claims.experiment("fuzzy_critic_learning")
    e = traj["e"]
    assert np.abs(e).max() <= np.abs(e[0]).max() + 1e-9
    assert np.abs(window(traj, "e", 5.0)).max() < 0.25
    first, last = rms(window(traj, "e", 0, 5)), rms(window(traj, "e", 15))
    assert last <= first / 2, (first, last)
    R = traj["critic_output"]
    assert np.abs(R).max() > 0.1
    assert np.all(np.abs(R) <= 1.0 + traj["critic_W_norm"][:, None] + 1e-12)


# --- refusals ------------------------------------------------------------------------------

REFUSALS = [
    (("controller=fuzzy", "controller.rules.q.sets=0"),
     "controller.rules.q.sets: must be an integer >= 1"),
    (("controller=fuzzy", "+controller.rules.x={sets: 2}"),
     "controller.rules.x: not a signal; allowed: e, edot, r, q"),
    (("controller=fuzzy", "controller.rules.q.sets=30"),
     "controller.rules: the grid would have 8100 rules"),
    (("controller=fuzzy_elastic", "controller.bound_ratio=0.5"),
     "controller.bound_ratio: must be >= 1, got 0.5"),
    (("controller=fuzzy_elastic", "controller.Kc=-1"), "controller.Kc: must be > 0"),
    (("controller=anfis", "controller.inertia=-1"),
     "controller.inertia: must be symmetric positive definite"),
    (("controller=anfis", "controller.velocity_rules.qdot.range=[1,-1]"),
     "controller.velocity_rules.qdot.range: must be [low, high] with low < high"),
    (("controller=fuzzy_critic", "controller.alpha=0"), "controller.alpha: must be > 0"),
]


@pytest.mark.parametrize("overrides, message", REFUSALS)
def test_bad_constants_are_refused_naming_the_key(overrides, message):
    with pytest.raises(ConfigError) as err:
        build(compose(list(overrides)))
    assert str(err.value).startswith(message), str(err.value)


@pytest.mark.parametrize("index", [0, 3, 5, 7])  # one per controller, through the command line
def test_bad_constants_are_refused_by_the_command_in_one_line(tmp_path, index):
    overrides, message = REFUSALS[index]
    assert_refused(nnfb("run", *overrides, cwd=tmp_path), tmp_path, message)


def test_nnfb_list_describes_the_fuzzy_controllers(tmp_path):
    out = nnfb("list", "controller", cwd=tmp_path).stdout
    lines = {line.split()[0]: line for line in out.splitlines()[1:] if line.strip()}
    assert "Gaussian sets" in lines["fuzzy"]
    assert "elastic" in lines["fuzzy_elastic"].lower()
    assert "Takagi-Sugeno" in lines["anfis"]
    assert "critic" in lines["fuzzy_critic"]


def test_fuzzy_controllers_run_on_a_one_joint_plant():
    """The rule grid follows the plant: on ``lagrange1`` (1 DOF) 3 x 3 sets give 9 rules."""
    setup = build(compose(["plant=lagrange1", "controller=fuzzy"]))
    assert setup.controller.grid.n_rules == 9
