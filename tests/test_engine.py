"""Numerics of the engine: convergence order, agreement with an adaptive solver, vmap,
divergence and interruption."""

import jax.numpy as jnp
import numpy as np
import pytest

from nnfbctl import simulate, simulate_batch
from nnfbctl.controllers.classical.pd import PD
from nnfbctl.controllers.nn.lewis_nn import LewisNN
from nnfbctl.engine.adaptive import simulate_adaptive
from nnfbctl.plants.twolink import TwoLinkArm
from nnfbctl.references.sinusoid import Sinusoid


def _final_q(dt, t_final=2.0):
    plant = TwoLinkArm.create(q0=(0.2, -0.1))
    traj = simulate(plant, PD.create(20 * jnp.eye(2), 5 * jnp.eye(2)), Sinusoid.lewis(),
                    t_final=t_final, dt=dt, every=1)
    return traj["q"][-1]


def test_rk4_is_fourth_order():
    reference = _final_q(2.5e-4)
    err = [np.max(np.abs(_final_q(dt) - reference)) for dt in (4e-3, 2e-3)]
    assert 12 < err[0] / err[1] < 20


def test_euler_is_first_order():
    plant = TwoLinkArm.create(q0=(0.2, -0.1))
    ctrl = PD.create(20 * jnp.eye(2), 5 * jnp.eye(2))
    run = lambda dt: simulate(plant, ctrl, Sinusoid.lewis(), t_final=1.0, dt=dt, every=1,
                              method="euler")["q"][-1]
    reference = _final_q(1e-3, t_final=1.0)
    ratio = np.max(np.abs(run(2e-3) - reference)) / np.max(np.abs(run(1e-3) - reference))
    assert 1.8 < ratio < 2.2


def test_rk4_agrees_with_adaptive_solver():
    plant, ref = TwoLinkArm.create(), Sinusoid.lewis()
    ctrl = LewisNN.create(20 * jnp.eye(2), 5 * jnp.eye(2))
    fixed = simulate(plant, ctrl, ref, t_final=5.0, dt=1e-3, every=10)
    adaptive = simulate_adaptive(plant, ctrl, ref, t_final=5.0, dt=1e-3, every=10,
                                 rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(adaptive.t, fixed.t, atol=1e-12)
    assert np.max(np.abs(fixed["q"] - adaptive["q"])) < 1e-6
    assert np.max(np.abs(fixed["W_norm"] - adaptive["W_norm"])) < 1e-5


def test_vmapped_members_equal_single_runs():
    ref = Sinusoid.lewis()
    gains = [10.0, 20.0, 40.0]
    members = [LewisNN.create(kv * jnp.eye(2), 5 * jnp.eye(2), seed=i) for i, kv in
               enumerate(gains)]
    plants = [TwoLinkArm.create(m2=m) for m in (2.3, 2.0, 2.6)]
    batch = simulate_batch(plants, members, [ref] * 3, t_final=2.0)
    for p, member, traj in zip(plants, members, batch):
        alone = simulate(p, member, ref, t_final=2.0)
        for name in ("q", "tau", "W_norm", "V_norm"):
            np.testing.assert_allclose(traj[name], alone[name], rtol=1e-10, atol=1e-12)


def test_divergence_is_detected_and_the_run_cut():
    plant = TwoLinkArm.create()
    unstable = PD.create(4000 * jnp.eye(2), 5 * jnp.eye(2))
    traj = simulate(plant, unstable, Sinusoid.lewis(), t_final=5.0, dt=1e-2, every=1,
                    method="euler")
    assert traj.status == "diverged"
    assert 0 < traj.t_diverged < 5.0
    assert traj.t[-1] < traj.t_diverged
    assert np.all(np.isfinite(traj["q"]))


def test_interrupted_run_keeps_finished_segments():
    def interrupt_after_first(done, total):
        if done == 1:
            raise KeyboardInterrupt

    traj = simulate(TwoLinkArm.create(), PD.create(20 * jnp.eye(2), 5 * jnp.eye(2)),
                    Sinusoid.lewis(), t_final=20.0, every=10, progress=interrupt_after_first)
    assert traj.status == "interrupted"
    assert 0 < traj.n_samples < 2001
    assert np.all(np.isfinite(traj["q"]))


def test_a_stop_signal_inside_a_gc_callback_is_raised_after_it():
    """Ctrl-C while a garbage-collector callback runs (JAX's ``_xla_gc_callback``: a run
    interrupted there printed "Exception ignored" and ran to its end with 0) is raised once
    the callback is over."""
    import gc
    import signal
    import time

    from nnfbctl.kernel import interrupts

    fired = []

    def ctrl_c_inside(phase, _info):
        if phase == "start" and not fired:
            fired.append(phase)
            signal.raise_signal(signal.SIGINT)

    with interrupts.handled():
        gc.callbacks.append(ctrl_c_inside)
        try:
            with pytest.raises(KeyboardInterrupt):
                gc.collect()
                time.sleep(5)  # sent again within 10 ms
        finally:
            gc.callbacks.remove(ctrl_c_inside)
        assert fired and interrupts.received() and interrupts.exit_status() == 130


def test_a_stop_signal_whose_exception_a_library_dropped_still_stops_the_run():
    """Ctrl-C whose ``KeyboardInterrupt`` a library caught and dropped (once seen: a 2000 s
    run interrupted after 1.4 s ran to its end and exited with 0) stops the simulation at its
    next segment, fixed-step and adaptive."""
    import signal

    from nnfbctl.engine.adaptive import simulate_adaptive
    from nnfbctl.kernel import interrupts

    components = (TwoLinkArm.create(), PD.create(20 * jnp.eye(2), 5 * jnp.eye(2)),
                  Sinusoid.lewis())
    for run in (lambda: simulate(*components, t_final=20.0, every=10),
                lambda: simulate_adaptive(*components, t_final=1.0)):
        with interrupts.handled():
            try:
                signal.raise_signal(signal.SIGINT)
            except KeyboardInterrupt:
                pass  # the library's code
            traj = run()
        assert traj.status == "interrupted" and traj.n_samples == 0
    assert run().status == "ok"


def test_a_stop_signal_while_compiling_is_raised_once_the_executable_is_built():
    """Ctrl-C while a simulation is traced and compiled stops the run after compiling, not
    inside JAX (an exception there leaves its tracing state half-changed)."""
    import signal
    import time

    from nnfbctl.engine import simulate as engine
    from nnfbctl.kernel import interrupts

    def doubled_after_ctrl_c(x):
        signal.raise_signal(signal.SIGINT)
        return 2.0 * x

    kind = ("ctrl-c test", time.time_ns())  # never kept on disk before: it is traced
    with interrupts.handled():
        with pytest.raises(KeyboardInterrupt) as stopped:
            engine._compile(kind, doubled_after_ctrl_c, np.ones(3))
        assert not isinstance(stopped.value, interrupts.HeldInterrupt)  # no output was written
        assert interrupts.exit_status() == 130
    compiled, seconds = engine._compile(kind, doubled_after_ctrl_c, np.ones(3))
    assert seconds == 0.0
    np.testing.assert_array_equal(compiled(np.ones(3)), 2.0 * np.ones(3))


@pytest.mark.parametrize("t_final,dt,every,match", [
    (1.0005, 1e-3, 1, "whole multiple"),
    (1.0, 1e-3, 7, "must divide"),
])
def test_step_plan_is_checked(t_final, dt, every, match):
    with pytest.raises(ValueError, match=match):
        simulate(TwoLinkArm.create(), PD.create(jnp.eye(2), jnp.eye(2)), Sinusoid.lewis(),
                 t_final=t_final, dt=dt, every=every)


def test_short_horizons_of_one_structure_share_one_executable():
    """A run of one segment pads its blocks to a power of two: 0.05 s, 0.08 s and 0.1 s of one
    structure (11, 17 and 21 samples: 16, 32 and 32 blocks) compile twice, not three times, and
    the padded run keeps exactly its own samples."""
    import jax.numpy as jnp

    from nnfbctl.engine import simulate as engine
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.sinusoid import Sinusoid

    parts = TwoLinkArm.create(), PD.create(21.0 * jnp.eye(2), 5.0 * jnp.eye(2)), Sinusoid.lewis()
    engine._compiled.clear()  # this process's executables: what this test compiles is counted
    runs = [simulate(*parts, t_final=t, dt=1e-3, every=5, final_window=0.01)
            for t in (0.08, 0.1, 0.05)]
    assert [r.n_samples for r in runs] == [17, 21, 11]
    assert runs[0].compile_seconds > 0 and runs[2].compile_seconds > 0
    assert runs[1].compile_seconds == 0.0  # the executable of 0.08 s
    np.testing.assert_array_equal(runs[1]["e"][:17], runs[0]["e"])


def test_a_large_gradient_program_keeps_its_loops_out_of_one_kernel(monkeypatch):
    """``compile_gradient`` compiles the gradient of a short PD run with its scan as one kernel
    (XLA's ``xla_cpu_small_call``) while the program is below the size limit, and without it
    above (the limit set to 0 here), keeping a pass the user's ``XLA_FLAGS`` disable; both
    executables give the same gradient, which a finite difference confirms."""
    import jax

    from nnfbctl.engine import simulate as engine

    plant, reference = TwoLinkArm.create(q0=(0.2, -0.1)), Sinusoid.lewis()

    def final_rms(kv):
        controller = PD.create(kv * jnp.eye(2), 5 * jnp.eye(2))
        _, _, sums = engine.logged_signals((plant, controller, reference), t_final=0.1,
                                           dt=1e-3, final_window=0.05)
        return jnp.sqrt(jnp.sum(sums["e2_final"]) / sums["count_final"])

    one_kernel = engine.compile_gradient(jax.grad(final_rms), 20.0)
    monkeypatch.setattr(engine, "ONE_KERNEL_GRADIENT_MAX_LINES", 0)
    monkeypatch.setenv("XLA_FLAGS", "--xla_cpu_enable_fast_math=false "
                                    "--xla_disable_hlo_passes=zero-sized-hlo-elimination")
    assert engine._disabled_passes_of_the_user() == ["zero-sized-hlo-elimination"]
    separate = engine.compile_gradient(jax.grad(final_rms), 20.0)
    assert 'xla_cpu_small_call="true"' in one_kernel.as_text()
    assert 'xla_cpu_small_call="true"' not in separate.as_text()
    step, value = 1e-4, jax.jit(final_rms)
    difference = (value(20.0 + step) - value(20.0 - step)) / (2 * step)
    np.testing.assert_allclose(float(separate(20.0)), float(one_kernel(20.0)), rtol=1e-12)
    np.testing.assert_allclose(float(one_kernel(20.0)), float(difference), rtol=1e-5)


def test_the_bench_anchor_in_c_equals_the_engine_to_round_off():
    """``make bench``'s plain C loop of W1 (bench/w1_reference.c, the same arithmetic written
    out: arm, Lewis NN, RK4 stages) logs the samples the engine logs, to round-off: a ratio
    against it compares the same computation."""
    from nnfbctl.evidence.bench import bench_reference

    reference = bench_reference(1)
    if reference is None:
        pytest.skip("no C compiler on PATH")
    assert reference["difference"] < 1e-12


def test_the_batched_closed_loop_is_device_code_only(monkeypatch):
    """The batched segment of a sweep lowers to device operations alone: no host callback and
    no device named, so it runs on an accelerator as it is (docs/design.md "On a GPU")."""
    import jax

    from nnfbctl.engine import simulate as engine

    lowered = {}
    compile_as_before = engine._compile

    def lowering(kind, fn, *args):
        lowered[kind[0]] = jax.jit(fn).lower(*args).as_text()
        return compile_as_before(kind, fn, *args)

    monkeypatch.setattr(engine, "_compile", lowering)
    controllers = [LewisNN.create(kv * jnp.eye(2), 5 * jnp.eye(2)) for kv in (10.0, 20.0)]
    simulate_batch([TwoLinkArm.create()] * 2, controllers, [Sinusoid.lewis()] * 2, t_final=0.05,
                   every=5, final_window=0.01)
    assert set(lowered) == {"init", "segment"}
    for text in lowered.values():
        assert "callback" not in text and "custom_call" not in text
        assert "mhlo.sharding" not in text and "device" not in text.lower()
