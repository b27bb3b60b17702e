"""The arms with drive dynamics (``plant=rled``, ``plant=flexjoint``) and their NN backstepping
controllers: the physics against power balances, the outputs by name in the run folder, the
refusals of bad constants and of controllers that cannot read the plant."""

import jax
import jax.numpy as jnp
import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import nnfb
from test_reliability_input import assert_refused

from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.plants.flexjoint import FlexJoint
from nnfbctl.plants.rled import RLED
from nnfbctl.plants.twolink import TwoLinkArm

SHORT = ("sim.t_final=0.2",)


def total_energy_rate(energy, dynamics, x, u):
    """``dE/dt`` along the plant's motion, by forward-mode differentiation of ``energy``."""
    return jax.jvp(energy, (x,), (dynamics(0.0, x, u),))[1]


def arm_energy(model, q, qdot):
    return model.kinetic_energy(q, qdot) + model.potential_energy(q)


def random_states(size, count=10, seed=4):
    rng = np.random.default_rng(seed)
    return [(jnp.asarray(rng.uniform(-2, 2, size)), jnp.asarray(rng.uniform(-5, 5, 2)))
            for _ in range(count)]


def test_rled_power_balance():
    """With ``K_T = K_B`` the motor converts power without loss, so the arm's mechanical energy
    plus the magnetic energy ``L i^2 / 2`` changes at the electrical input power less the
    copper losses: ``dE/dt = u_e . i - R i^2`` (no friction)."""
    plant = RLED.create(L=[0.3, 0.7], R=[1.5, 0.8], K_T=[1.3, 2.0], K_B=[1.3, 2.0])
    model = plant.model

    def energy(x):
        q, qdot, i = x[:2], x[2:4], x[4:]
        return arm_energy(model, q, qdot) + 0.5 * jnp.sum(plant.L * i**2)

    for x, u in random_states(6):
        i = x[4:]
        expected = u @ i - jnp.sum(plant.R * i**2)
        np.testing.assert_allclose(total_energy_rate(energy, plant.dynamics, x, u), expected,
                                   rtol=1e-10, atol=1e-10)


def test_rled_dynamics_are_the_arm_driven_by_its_currents():
    """``qddot`` is the two-link arm's under ``tau = K_T i``;
    ``idot = (u - R i - K_B qdot) / L``."""
    plant = RLED.create(L=0.2, R=2.0, K_T=3.0, K_B=0.5, m2=1.7)
    arm = TwoLinkArm.create(m2=1.7)
    for x, u in random_states(6):
        rate = plant.dynamics(0.0, x, u)
        np.testing.assert_allclose(rate[:4], arm.dynamics(0.0, x[:4], 3.0 * x[4:]), rtol=1e-12)
        np.testing.assert_allclose(rate[4:], (u - 2.0 * x[4:] - 0.5 * x[2:4]) / 0.2, rtol=1e-12)


def test_flexjoint_power_balance():
    """Links, motors and springs exchange energy without loss: ``E = E_arm + J thetadot^2 / 2
    + K (theta - q)^2 / 2`` changes at the motor power less the motor damping,
    ``dE/dt = u . thetadot - B thetadot^2`` (no friction)."""
    plant = FlexJoint.create(K=[80.0, 300.0], J=[0.2, 0.05], B=[1.5, 0.0])
    model = plant.model

    def energy(x):
        q, qdot, theta, theta_dot = x[:2], x[2:4], x[4:6], x[6:]
        return (arm_energy(model, q, qdot) + 0.5 * jnp.sum(plant.J * theta_dot**2)
                + 0.5 * jnp.sum(plant.K * (theta - q) ** 2))

    for x, u in random_states(8):
        theta_dot = x[6:]
        expected = u @ theta_dot - jnp.sum(plant.B * theta_dot**2)
        np.testing.assert_allclose(total_energy_rate(energy, plant.dynamics, x, u), expected,
                                   rtol=1e-10, atol=1e-10)


def test_flexjoint_motor_starts_with_the_link_unless_told():
    plant = FlexJoint.create(q0=[0.3, -0.1], qdot0=[0.2, 0.0])
    np.testing.assert_array_equal(plant.initial_state()[4:], [0.3, -0.1, 0.2, 0.0])
    plant = FlexJoint.create(q0=[0.3, -0.1], motor_angle0=[0.5, 0.5])
    np.testing.assert_array_equal(plant.initial_state()[4:6], [0.5, 0.5])


@pytest.mark.parametrize("plant, controller, columns, input_label", [
    ("rled", "nn_backstepping", ["u_e_1", "i_1", "i_2", "i_d_1", "current_error_2",
                                 "inner_W_norm"], "u_e [V]"),
    ("flexjoint", "nn_flexjoint_backstepping",
     ["tau_1", "motor_angle_1", "motor_angle_2", "motor_velocity_2", "motor_angle_desired_1",
      "motor_angle_error_2", "inner_V_norm"], "τ [N·m]"),
])
def test_run_folder_names_the_drive_states(tmp_path, plant, controller, columns, input_label):
    """The run writes every file; the drive's states and the inner loop's signals are columns
    named after them (vector entries ``_1``, ``_2``), beside the link's ``q_1``; the figure
    plots the plant's input under its name and unit."""
    import nnfbctl
    from nnfbctl.record import figures

    result = nnfb("run", f"plant={plant}", f"controller={controller}", *SHORT,
                  "hydra.run.dir=out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    names = pq.read_table(tmp_path / "out" / "timeseries.parquet").column_names
    assert set(columns + ["q_1", "qdot_2", "qd_1", "e_1", "r_2"]) <= set(names), names
    assert (tmp_path / "out" / "recording.rrd").stat().st_size > 0
    fig = figures.run_figure(nnfbctl.load_run(tmp_path / "out"))
    assert fig.axes[2].get_ylabel() == input_label


@pytest.mark.parametrize("plant", ["rled", "flexjoint"])
def test_arm_is_drawn_from_the_link_angles(plant):
    setup = build(compose([f"plant={plant}", "controller=pd"]))
    assert setup.plant.can_draw()
    q = jnp.array([0.4, -0.9])
    np.testing.assert_allclose(setup.plant.drawing(q), TwoLinkArm.create().drawing(q))


@pytest.mark.parametrize("overrides, message", [
    (["plant=rled", "plant.L=[0.1,0]"], "plant.L: must be > 0, got [0.1, 0]"),
    (["plant=rled", "plant.K_T=-1"], "plant.K_T: must be > 0, got -1"),
    (["plant=rled", "plant.K_B=0"], "plant.K_B: must be > 0, got 0"),
    (["plant=rled", "plant.L=[1,2,3]"], "plant.L: must be a number or a list of 2"),
    (["plant=rled", "plant.m2=0"], "plant.m2: must be > 0, got 0"),
    (["plant=flexjoint", "plant.J=0"], "plant.J: must be > 0, got 0"),
    (["plant=flexjoint", "plant.B=-0.5"], "plant.B: must be >= 0, got -0.5"),
    (["plant=flexjoint", "plant.motor_angle0=[1,2,3]"], "plant.motor_angle0: must be a number"),
    (["plant=rled", "controller=nn_backstepping", "controller.K_eta=-5"],
     "controller.K_eta: must be symmetric positive definite"),
    (["plant=rled", "controller=nn_backstepping", "controller.torque_constant=0"],
     "controller.torque_constant: must be > 0, got 0"),
    (["plant=rled", "controller=nn_backstepping", "controller.inner_F=0"],
     "controller.inner_F: must be > 0, got 0"),
    (["plant=rled", "controller=nn_backstepping", "controller.inner_hidden=0"],
     "controller.inner_hidden: must be an integer >= 1"),
    (["plant=flexjoint", "controller=nn_flexjoint_backstepping", "controller.T_f=0"],
     "controller.T_f: must be > 0, got 0"),
    (["plant=flexjoint", "controller=nn_flexjoint_backstepping", "controller.stiffness=-1"],
     "controller.stiffness: must be > 0, got -1"),
    (["plant=flexjoint", "controller=nn_flexjoint_backstepping", "controller.Lam_motor=[1,-1]"],
     "controller.Lam_motor: must be symmetric positive definite"),
    (["plant=rled", "controller=nn_backstepping", "world.measured=[q,qdot]"],
     "needs the measured output(s) i, which this plant does not measure"),
    (["plant=rled", "+world.noise.motor_angle=0.1"],
     "world.noise.motor_angle: the plant has no output 'motor_angle'; its outputs: q, qdot, i"),
])
def test_bad_constants_are_refused_by_key(overrides, message):
    with pytest.raises(ConfigError) as err:
        build(compose(overrides))
    assert message in str(err.value), str(err.value)


@pytest.mark.parametrize("overrides, fragment", [
    (["plant=rled", "plant.L=0"], "plant.L: must be > 0, got 0"),
    (["plant=flexjoint", "plant.K=[100,-1]"], "plant.K: must be > 0, got [100, -1]"),
    (["controller=nn_backstepping"], "controller: nn_backstepping needs the measured output(s) "
                                     "i, which this plant does not measure"),
    (["plant=rled", "controller=nn_flexjoint_backstepping"],
     "controller: nn_flexjoint_backstepping needs the measured output(s) motor_angle, "
     "motor_velocity"),
])
def test_cli_refuses_in_one_line_without_a_folder(tmp_path, overrides, fragment):
    assert_refused(nnfb("run", *overrides, *SHORT, cwd=tmp_path), tmp_path, fragment)


def test_measurement_noise_reaches_the_current():
    """``world.noise.i`` is seeded noise on the measured current only; the logged current is
    the true one."""
    setup = build(compose(["plant=rled", "+world.noise.i=0.5"]))
    x = setup.plant.initial_state()
    meas = setup.plant.measure(0.0, x)
    assert np.all(meas.i != 0) and np.all(meas.q == 0)
    assert np.all(setup.plant.true_measurement(x).i == 0)


def test_nnfb_list_describes_the_drives(tmp_path):
    plants = nnfb("list", "plant", cwd=tmp_path).stdout
    controllers = nnfb("list", "controller", cwd=tmp_path).stdout
    assert "rled  " in plants and "armature circuits" in plants
    assert "flexjoint  " in plants and "joint springs" in plants
    assert "nn_backstepping  " in controllers and "desired current" in controllers
    assert "nn_flexjoint_backstepping  " in controllers and "spring torque" in controllers
