"""The flexible link (``plant=flexlink``) and its singular-perturbation controller: the physics
against independent computations, the outputs and the drawing, refusals from the command line."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import nnfb

import nnfbctl
from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.plants.flexlink import FlexLink, clamped_free_shapes

# beta_i L of the clamped-free beam as tabulated (Blevins, Formulas for Natural Frequency and
# Mode Shape, Table 8-1)
TABULATED_BETA_L = (1.87510407, 4.69409113)
ARM = dict(EI=1.0, rho=0.2, length=0.5, J_hub=0.1, m_tip=0.1, J_tip=0.0005)


def random_states(plant, count, seed=0):
    rng = np.random.default_rng(seed)
    scale = np.r_[1.0, 0.02 * np.ones(plant.modes), 2.0, 0.5 * np.ones(plant.modes)]
    return [jnp.asarray(rng.uniform(-1, 1, scale.size) * scale) for _ in range(count)]


@pytest.mark.parametrize("modes", [1, 2])
def test_locked_hub_frequencies_are_the_euler_bernoulli_ones(modes):
    """Without payload the assumed modes are the beam's own: with the hub held, the frequencies
    of ``Mff q'' + Kff q = 0`` are ``(beta_i L)^2 sqrt(EI / (rho L^4))`` with the tabulated
    ``beta_i L`` (the plant finds its roots itself and integrates the shapes numerically)."""
    EI, rho, length = 2.5, 0.3, 0.8
    model = FlexLink.create(modes, EI=EI, rho=rho, length=length, m_tip=0.0, J_tip=0.0).model
    omega = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(model.Mff, model.Kff)).real))
    expected = np.array(TABULATED_BETA_L[:modes]) ** 2 * np.sqrt(EI / (rho * length**4))
    np.testing.assert_allclose(omega, expected, rtol=1e-7)


def independent_lagrangian(plant, p):
    """The Lagrangian from the kinematics alone: every point of the beam at
    ``R(theta) [x, w(x)]``, its speed by differentiation, the payload at the tip turning with
    the beam's slope there; the elastic energy from the curvature, by trapezoids."""
    x = np.linspace(0.0, 1.0, 4001)
    shape, slope, curvature = clamped_free_shapes(np.array(TABULATED_BETA_L[:plant.modes]), x)
    length = p["length"]

    def points(q):
        w = shape @ q[1:]
        c, s = jnp.cos(q[0]), jnp.sin(q[0])
        return jnp.stack([c * x * length - s * w, s * x * length + c * w], 1)

    def integral(values):
        return length * jnp.sum((values[1:] + values[:-1]) / 2) / (x.size - 1)

    def lagrangian(q, q_dot):
        speed = jax.jvp(points, (q,), (q_dot,))[1]
        tip_turn = q_dot[0] + slope[-1] @ q_dot[1:] / length
        kinetic = (p["J_hub"] * q_dot[0] ** 2 + p["rho"] * integral(jnp.sum(speed**2, 1))
                   + p["m_tip"] * jnp.sum(speed[-1] ** 2) + p["J_tip"] * tip_turn**2) / 2
        elastic = p["EI"] / length**4 * integral((curvature @ q[1:]) ** 2) / 2
        return kinetic - elastic

    return lagrangian


@pytest.mark.parametrize("modes", [1, 2])
def test_mass_matrix_and_accelerations_against_the_lagrangian(modes):
    """``M(qf)`` equals the Hessian in the rates of the kinetic energy of the beam's points, is
    symmetric positive definite, and the plant's accelerations are Lagrange's equations of that
    independent Lagrangian with the torque at the hub."""
    plant = FlexLink.create(modes, **ARM)
    lagrangian = independent_lagrangian(plant, ARM)
    hessian = jax.jit(jax.hessian(lagrangian, argnums=1))
    gradient = jax.jit(jax.grad(lagrangian))
    coupling = jax.jit(jax.jacfwd(jax.grad(lagrangian, argnums=1), argnums=0))
    n = 1 + modes
    for state in random_states(plant, 5):
        q, q_dot = state[:n], state[n:]
        M = plant.model.mass_matrix(q[1:])
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(np.asarray(M)).min() > 0
        M_lagrange = hessian(q, q_dot)
        np.testing.assert_allclose(M, M_lagrange, rtol=1e-6, atol=1e-9)
        tau = jnp.array([0.7])
        force = (jnp.r_[tau, jnp.zeros(modes)] + gradient(q, q_dot)
                 - coupling(q, q_dot) @ q_dot)
        expected = jnp.linalg.solve(M_lagrange, force)
        np.testing.assert_allclose(plant.dynamics(0.0, state, tau)[n:], expected,
                                   rtol=1e-5, atol=1e-6)


def rk4_energy(plant, state, dt=1e-4, steps=3000):
    """The total energy along an RK4 integration of the plant with zero input."""
    n = 1 + plant.modes
    f = lambda x: plant.dynamics(0.0, x, jnp.zeros(1))

    def step(x, _):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x, plant.model.energy(x[1:n], x[n:])

    return jax.lax.scan(step, state, None, length=steps)[1]


@pytest.mark.parametrize("modes", [1, 2])
def test_energy_is_conserved_without_input_and_damping(modes):
    """With ``tau = 0`` and ``damping = 0`` the energy stays constant over 0.3 s of a spinning,
    vibrating link (relative drift < 1e-9); with damping it falls."""
    plant = FlexLink.create(modes, **ARM)
    state = jnp.asarray(np.r_[0.3, 0.02 * np.ones(modes), 3.0, -0.4 * np.ones(modes)])
    energy = np.asarray(rk4_energy(plant, state))
    assert np.ptp(energy) / energy[0] < 1e-9
    damped = np.asarray(rk4_energy(FlexLink.create(modes, **ARM, damping=0.05), state))
    assert damped[-1] < 0.99 * damped[0] and np.all(np.diff(damped) <= 1e-9 * damped[0])


def test_power_balance_with_torque_and_damping():
    """``dE/dt = theta' tau - qf'^T Dff qf'`` at random states: the torque works on the hub
    only (``Br = 1``, ``Bf = 0``)."""
    plant = FlexLink.create(2, **ARM, damping=0.02)
    model = plant.model
    energy = lambda x: model.energy(x[1:3], x[3:])
    for state in random_states(plant, 5, seed=1):
        tau = jnp.array([1.3])
        rate = jax.jvp(energy, (state,), (plant.dynamics(0.0, state, tau),))[1]
        expected = state[3] * tau[0] - state[4:] @ model.Dff @ state[4:]
        np.testing.assert_allclose(rate, expected, rtol=1e-9, atol=1e-12)


def test_drawing_is_the_bent_beam():
    """The drawn beam starts at the hub, ends at ``R(theta) [L, sum qf]``, and is straight
    without the modes (the desired link)."""
    plant = FlexLink.create(2, **ARM)
    theta, delta = 0.4, jnp.array([0.03, -0.01])
    points = plant.drawing(jnp.array([theta]), mode=delta)
    c, s = np.cos(theta), np.sin(theta)
    np.testing.assert_allclose(points[0], [0, 0], atol=1e-15)
    np.testing.assert_allclose(points[-1], [c * 0.5 - s * 0.02, s * 0.5 + c * 0.02], atol=1e-12)
    straight = plant.drawing(jnp.array([theta]))
    np.testing.assert_allclose(straight[:, 1] * c - straight[:, 0] * s, 0, atol=1e-15)


def recorded_tips(path):
    """The last drawn point of the link at each time of the Rerun recording, in time order."""
    from rerun.chunk import RrdReader

    times, tips = [], []
    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path == "/arm/joints" and not chunk.is_static:
            batch = chunk.to_record_batch()
            times += batch.column("time").to_pylist()
            tips += [points[-1] for points in batch.column("Points2D:positions").to_pylist()]
    return np.asarray(tips)[np.argsort(times)]


@pytest.mark.slow
def test_outputs_in_the_run_folder_and_the_drawn_arm(tmp_path):
    """The parquet columns name the modes, the tip deflection and the deflection energy, and
    the controller's slow and fast torques; the Rerun recording and the animation draw the
    actual link bent (its tip off the straight line by the tip deflection)."""
    from nnfbctl.record.figures import arm_points

    result = nnfb("run", "plant=flexlink", "controller=nn_singular_perturbation",
                  "sim.t_final=0.3", "hydra.run.dir=run", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    frame = nnfbctl.load_run(tmp_path / "run")
    assert {"q_1", "qdot_1", "mode_1", "mode_2", "mode_rate_1", "mode_rate_2", "tip_deflection",
            "deflection_energy", "tau_1", "tau_slow_1", "tau_fast_1"} <= set(frame.columns)
    np.testing.assert_allclose(frame["tip_deflection"], frame["mode_1"] + frame["mode_2"])
    np.testing.assert_allclose(frame["tau_1"], frame["tau_slow_1"] + frame["tau_fast_1"])
    assert frame["mode_1"].abs().max() > 1e-4
    actual, desired = arm_points(frame)
    theta = frame["q_1"].to_numpy()
    tip = frame["tip_deflection"].to_numpy()
    normal = actual[:, -1, 1] * np.cos(theta) - actual[:, -1, 0] * np.sin(theta)
    np.testing.assert_allclose(normal, tip, atol=1e-12)
    assert actual.shape == desired.shape and actual.shape[1] > 2
    tips = recorded_tips(tmp_path / "run" / "recording.rrd")
    recorded = tips[:, 1] * np.cos(theta) - tips[:, 0] * np.sin(theta)
    np.testing.assert_allclose(recorded, tip, atol=1e-6)


BAD_INPUT = [
    ("plant.modes=3", "plant.modes: must be 1 or 2, got 3"),
    ("plant.modes=0", "plant.modes: must be 1 or 2, got 0"),
    ("plant.EI=0", "plant.EI: must be > 0, got 0"),
    ("plant.rho=-0.2", "plant.rho: must be > 0, got -0.2"),
    ("plant.length=0", "plant.length: must be > 0, got 0"),
    ("plant.J_hub=-1", "plant.J_hub: must be > 0, got -1"),
    ("plant.m_tip=-0.1", "plant.m_tip: must be >= 0, got -0.1"),
    ("plant.damping=-0.01", "plant.damping: must be >= 0, got -0.01"),
    ("plant.mode0=[0.1,0.2,0.3]", "plant.mode0: must be a number or a list of 2"),
    ("controller.fast_weight=0", "controller.fast_weight: must be > 0, got 0"),
    ("world.measured=[q,qdot]", "controller: nn_singular_perturbation needs the measured "
                                "output(s) mode, mode_rate"),
]
CLI_CASES = (0, 10)  # the others are refused by the same build, checked in-process


@pytest.mark.parametrize("override, message", BAD_INPUT)
def test_bad_input_is_refused_naming_the_key(override, message):
    with pytest.raises(ConfigError) as refused:
        build(compose(["plant=flexlink", "controller=nn_singular_perturbation", override]),
              {"controller": "nn_singular_perturbation"})
    assert str(refused.value).startswith(message) and "\n" not in str(refused.value)


@pytest.mark.parametrize("override, message", [BAD_INPUT[i] for i in CLI_CASES])
def test_bad_input_from_the_command_line_leaves_no_folder(tmp_path, override, message):
    result = nnfb("run", "plant=flexlink", "controller=nn_singular_perturbation", override,
                  cwd=tmp_path)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"nnfb: error: {message}"), result.stderr
    assert not (tmp_path / "outputs").exists()


def test_singular_perturbation_refused_on_a_plant_without_modes(tmp_path):
    result = nnfb("run", "plant=twolink", "controller=nn_singular_perturbation", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "nnfb: error: controller: nn_singular_perturbation needs the measured output(s) mode, "
        "mode_rate, which this plant does not measure (measured: q, qdot; see world.measured)")
    assert not (tmp_path / "outputs").exists()


def test_fast_gain_damps_the_modes_of_the_linear_closed_loop():
    """The fast design is a regulator of the fast subsystem: ``A - B K_f`` is stable, while the
    open fast subsystem (no damping) has its poles on the imaginary axis."""
    setup = build(compose(["plant=flexlink", "controller=nn_singular_perturbation"]))
    A, B = (np.asarray(a) for a in setup.plant.model.fast_subsystem())
    assert np.abs(np.linalg.eigvals(A).real).max() < 1e-9
    closed = A - B @ np.asarray(setup.controller.K_fast)[None]
    assert np.linalg.eigvals(closed).real.max() < -0.5


def test_plant_and_controller_described_by_nnfb_list(tmp_path):
    result = nnfb("list", cwd=tmp_path)
    assert result.returncode == 0
    lines = {line.split()[0]: line for line in result.stdout.splitlines() if line.strip()}
    assert "assumed modes" in lines["flexlink"]
    assert "Singular perturbation" in lines["nn_singular_perturbation"]
    assert "Tikhonov" in lines["flexlink_vibration"]


def test_mode_count_changes_the_state():
    one = build(compose(["plant=flexlink", "plant.modes=1"])).plant
    assert one.state_names == ("q_1", "mode_1", "qdot_1", "mode_rate_1")
    assert np.asarray(one.input_map).tolist() == [[1.0], [0.0]]
    with pytest.raises(ConfigError, match="plant.mode0: must be a number or a list of 1"):
        build(compose(["plant=flexlink", "plant.modes=1", "plant.mode0=[0.1,0.2]"]))
