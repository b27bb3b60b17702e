import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

# The suite checks arithmetic, not speed: XLA's backend at optimization level 0 compiles a closed
# loop in half the time and runs it slower, and XLA's older (elemental) fusion emitters compile a
# one-stage check in a third of the time; for the suite's short runs both are a net gain (results
# agree to round-off; docs/design.md). NNFB_TEST_XLA_OPTIMIZE=1 keeps XLA's defaults.
if (os.environ.get("NNFB_TEST_XLA_OPTIMIZE") != "1"
        and "--xla_backend_optimization_level=" not in os.environ.get("XLA_FLAGS", "")):
    os.environ["XLA_FLAGS"] = " ".join([os.environ.get("XLA_FLAGS", ""),
                                        "--xla_backend_optimization_level=0",
                                        "--xla_cpu_use_fusion_emitters=false"]).strip()

# Each xdist worker's XLA pool (where XLA also compiles) on a core of its own: chosen by pid, two
# workers share one core half the time, and then the suite's compiles take 1.6-1.9 times as long
worker = os.environ.get("PYTEST_XDIST_WORKER", "")
if worker.startswith("gw") and worker[2:].isdigit():
    os.environ.setdefault("NNFB_XLA_CORE", worker[2:])

# before anything loads NumPy: x64, the compilation cache, and NumPy's OpenBLAS limited to one
# thread (its idle threads otherwise make a least-squares solve a hundred times slower)
import nnfbctl  # noqa: E402, F401

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def eye2():
    import jax.numpy as jnp

    return jnp.eye(2)


def nnfb(*args, cwd, env=None, timeout=300, process=False):
    """``nnfb ARGS`` in ``cwd``; return the CompletedProcess. In this process through the
    command line's own code (:func:`nnfb_here`) unless the process itself is tested: with
    ``process=True``, with an environment of its own (``env``), or everywhere when
    ``NNFB_TEST_PROCESSES=1``: then the installed command runs as a subprocess."""
    # joblib's and Ray's workers outlive a call and keep the working folder they started in
    keeps_workers = any(a.startswith(("hydra/launcher=joblib", "hydra/launcher=ray"))
                        for a in args)
    if not (process or env or keeps_workers or os.environ.get("NNFB_TEST_PROCESSES") == "1"):
        return nnfb_here(*args, cwd=cwd)
    return nnfb_process(*args, cwd=cwd, env=env, timeout=timeout)


def nnfb_process(*args, cwd, env=None, timeout=300):
    """Run the installed ``nnfb`` command in ``cwd`` as a subprocess."""
    exe = Path(sys.executable).with_name("nnfb")
    full_env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    full_env.update(env or {})
    return subprocess.run([str(exe), *args], cwd=cwd, env=full_env, capture_output=True,
                          text=True, timeout=timeout)


def nnfb_here(*args, cwd):
    """``nnfb ARGS`` in this process, through the command line's own code (the same parsing,
    composition, checks, one-line report and exit status), for refusals and messages where the
    process itself is not what is tested: a CompletedProcess as :func:`nnfb` returns. The
    working folder, ``sys.argv`` and the loggers' handlers are put back afterwards."""
    import contextlib
    import io
    import logging

    from nnfbctl.commands.cli import main

    out, err = io.StringIO(), io.StringIO()
    loggers = {"": logging.getLogger(), "nnfb": logging.getLogger("nnfb")}
    saved = os.getcwd(), sys.argv, {n: (lg.handlers[:], lg.level) for n, lg in loggers.items()}
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as ex:
                code = ex.code if isinstance(ex.code, int) else int(ex.code is not None)
    finally:
        os.chdir(saved[0])
        sys.argv = saved[1]
        for name, (handlers, level) in saved[2].items():
            logger = logging.getLogger(name or None)
            for handler in logger.handlers[:]:
                if handler not in handlers:
                    logger.removeHandler(handler)
                    handler.close()
            logger.handlers[:] = handlers
            logger.setLevel(level)
    return subprocess.CompletedProcess(["nnfb", *args], code, out.getvalue(), err.getvalue())


def viewer_env(tmp_path):
    """The environment of a viewer process: no display, and Rerun's analytics off (its config in
    a folder of the test's), so the viewer contacts no host."""
    from nnfbctl.commands.viewer import rerun_executable

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["XDG_CONFIG_HOME"] = str(tmp_path / "config")
    subprocess.run([rerun_executable(), "analytics", "disable"], env=env, check=True,
                   capture_output=True, timeout=60)
    return env


@pytest.fixture
def experiment_file():
    """``write(name, text)`` puts a temporary experiment file into ``experiments/`` (removed
    after the test) and returns the name to pass as ``experiment=NAME``."""
    from nnfbctl.kernel.paths import EXPERIMENTS_DIR

    written = []

    def write(name, text):
        path = EXPERIMENTS_DIR / f"_test_{name}_{os.getpid()}.yaml"
        path.write_text(text)
        written.append(path)
        return path.stem

    yield write
    for path in written:
        path.unlink()


def pytest_configure(config):
    # A suite started in the background (``make test &``) inherits an ignored SIGINT, which nnfb
    # rightly keeps ignoring (as nohup asks); the tests that press Ctrl-C on a command need it
    # delivered as a terminal would, in this process and the commands it starts.
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    in_worker = "PYTEST_XDIST_WORKER" in os.environ or not getattr(config.option,
                                                                     "numprocesses", None)
    if os.environ.get("NNFB_COMPILE_PROFILE") and in_worker:  # tests/compile_profile.py
        from compile_profile import CompileProfile

        config.pluginmanager.register(CompileProfile(os.environ["NNFB_COMPILE_PROFILE"]))


# A worker's executables (the engine's and JAX's caches) grow past 2 GB over the suite: above
# this resident size they are released after a test, and later tests load what they need from
# the persistent compilation cache (NNFB_TEST_WORKER_MB sets it).
WORKER_MB = float(os.environ.get("NNFB_TEST_WORKER_MB", "1400"))


def resident_mb():
    try:
        return int(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf(
            "SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError):  # not Linux: no bound
        return 0.0


def pytest_runtest_teardown(item, nextitem):
    if resident_mb() > WORKER_MB:
        from nnfbctl.engine.simulate import release_compiled

        release_compiled()


def pytest_collection_modifyitems(config, items):
    """Every test marked ``full`` (``make test-full`` only) says why it is not in ``make
    test``: ``@pytest.mark.full("reason")``, where the reason names the test of ``make test``
    that checks the same thing more cheaply, or why nothing can."""
    for item in items:
        for mark in item.iter_markers("full"):
            if not (mark.args and isinstance(mark.args[0], str) and mark.args[0].strip()):
                raise pytest.UsageError(f"{item.nodeid}: pytest.mark.full needs its reason")
        item.add_marker(pytest.mark.xdist_group(worker_group(item)))


SPLIT_BY_PLANT = {"test_conformance.py"}  # the pair matrix: 700 s of make test-full in one file


def worker_group(item):
    """The tests that share what they build on one worker (``--dist loadgroup``, the Makefile's):
    a file's tests together; the conformance walk's of ``make test-full`` only by plant, so that
    its matrix spreads over the workers."""
    group = item.path.name
    params = getattr(getattr(item, "callspec", None), "params", {})
    if group in SPLIT_BY_PLANT and "plant" in params and item.get_closest_marker("full"):
        group += f"[{params['plant']}]"
    return group
