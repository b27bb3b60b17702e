"""Physical properties of the two-link arm (CATALOG 1.1)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from nnfbctl import simulate
from nnfbctl.controllers.base import NO_STATE
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.protocols import Controller
from nnfbctl.kernel.pytree import component
from nnfbctl.plants.twolink import TwoLinkArm, TwoLinkModel
from nnfbctl.plants.world import in_world
from nnfbctl.references.setpoint import SetPoint

rng = np.random.default_rng(42)
STATES = rng.uniform(-np.pi, np.pi, size=(200, 4)) * np.array([1, 1, 2, 2])


@pytest.fixture
def model():
    return TwoLinkModel.create(m1=0.8, m2=2.3, a1=1.0, a2=1.0)


def test_inertia_symmetric_positive_definite(model):
    for x in STATES:
        M = np.asarray(model.M(jnp.asarray(x[:2])))
        np.testing.assert_allclose(M, M.T, atol=0)
        assert np.linalg.eigvalsh(M).min() > 1e-3


def test_Mdot_minus_2Vm_is_skew_symmetric(model):
    for x in STATES[:50]:
        q, qdot = jnp.asarray(x[:2]), jnp.asarray(x[2:])
        _, Mdot = jax.jvp(model.M, (q,), (qdot,))
        N = np.asarray(Mdot - 2 * model.Vm(q, qdot))
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-12)


def test_regressor_times_masses_equals_model_terms(model):
    for x in STATES[:50]:
        q, qdot = jnp.asarray(x[:2]), jnp.asarray(x[2:])
        z1, z2 = jnp.asarray(rng.normal(size=2)), jnp.asarray(rng.normal(size=2))
        Y = model.mass_regressor(q, qdot, z1, z2)
        direct = model.M(q) @ z1 + model.Vm(q, qdot) @ z2 + model.G(q)
        np.testing.assert_allclose(Y @ model.masses, direct, rtol=1e-12, atol=1e-12)


def test_gravity_is_gradient_of_potential(model):
    for x in STATES[:20]:
        q = jnp.asarray(x[:2])
        np.testing.assert_allclose(jax.grad(model.potential_energy)(q), model.G(q), atol=1e-12)


@component
class GravityCompensation(Controller):
    """tau = G(q) of the true model: M qddot + Vm qdot = 0, so the kinetic energy is constant."""

    model: TwoLinkModel

    def initial_state(self):
        return NO_STATE

    def control(self, t, meas, ref, z):
        return self.model.G(meas.q), NO_STATE, {}


def _energy_drift(plant, controller, kinetic_only):
    traj = simulate(plant, controller, SetPoint.create(0.0), t_final=5.0, dt=1e-3, every=10)
    model = plant.model
    q, qdot = traj["q"], traj["qdot"]
    energy = np.array([float(model.kinetic_energy(jnp.asarray(a), jnp.asarray(b)))
                       + (0.0 if kinetic_only else float(model.potential_energy(jnp.asarray(a))))
                       for a, b in zip(q, qdot)])
    return np.max(np.abs(energy - energy[0])) / np.abs(energy[0])


def test_energy_conserved_with_gravity_compensated():
    plant = TwoLinkArm.create(q0=(0.3, -0.4), qdot0=(1.0, -0.5))
    controller = GravityCompensation(plant.model)
    assert _energy_drift(plant, controller, kinetic_only=True) < 1e-9


def test_friction_dissipates_energy():
    plant = TwoLinkArm.create(q0=(0.3, -0.4), qdot0=(1.0, -0.5), friction_viscous=(0.5, 0.5))
    controller = GravityCompensation(plant.model)
    traj = simulate(plant, controller, SetPoint.create(0.0), t_final=5.0)
    ke = [float(plant.model.kinetic_energy(jnp.asarray(a), jnp.asarray(b)))
          for a, b in zip(traj["q"], traj["qdot"])]
    assert np.all(np.diff(ke) <= 1e-12) and ke[-1] < 0.8 * ke[0]


def test_payload_changes_the_mass_at_its_time():
    plant = in_world(TwoLinkArm.create(), payload_mass=1.5, payload_time=2.0)
    assert float(plant.model_at(1.999).m2) == pytest.approx(2.3)
    assert float(plant.model_at(2.0).m2) == pytest.approx(3.8)


def test_measurement_noise_is_seeded_and_held():
    plant = in_world(TwoLinkArm.create(), noise={"q": 0.01}, noise_period=0.01, seed=3)
    x = jnp.zeros(4)
    a, b = plant.measure(0.011, x), plant.measure(0.019, x)
    np.testing.assert_array_equal(a.q, b.q)
    assert np.std(np.asarray([plant.measure(t, x).q for t in np.arange(0, 10, 0.01)])) == (
        pytest.approx(0.01, rel=0.15))
    other = in_world(TwoLinkArm.create(), noise={"q": 0.01}, noise_period=0.01, seed=4)
    assert not np.allclose(other.measure(0.011, x).q, a.q)


def test_bounded_noise_disturbance_stays_in_its_bound():
    plant = in_world(TwoLinkArm.create(), disturbance="noise", disturbance_amplitude=(2.0, 1.0))
    samples = np.asarray([plant.world.disturbance(t) for t in np.linspace(0, 5, 500)])
    assert np.all(np.abs(samples) <= [2.0, 1.0]) and samples.std() > 0.3


@pytest.mark.parametrize("key,value", [("m1", -1.0), ("m2", 0.0), ("a1", -0.5)])
def test_non_positive_parameters_are_refused(key, value):
    with pytest.raises(ConfigError, match=f"{key}: must be > 0"):
        TwoLinkArm.create(**{key: value})
