"""Sweeps and runs under faults: a member that fails alone, folders written as chunks finish
(a SIGKILL keeps them), SIGTERM handled as Ctrl-C, workers that die with their parent, a stop
signal while outputs are written, the adaptive solver's divergence stop and interruption, and
the summary's own failures."""

import fcntl
import json
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import nnfb, nnfb_here

EXE = Path(sys.executable).with_name("nnfb")
METRICS = "record.sinks=[metrics]"


def sweep(tmp_path, name, *args):
    result = nnfb("run", "-m", f"hydra.sweep.dir=multirun/{name}", *args, cwd=tmp_path)
    return result, tmp_path / "multirun" / name


def metrics_of(folder):
    return json.loads((folder / "metrics.json").read_text())


def summary_rows(root):
    return pq.read_table(root / "summary.parquet").to_pylist()


class Terminal:
    """A command on a pseudo-terminal (so that its progress bars show), its output read as it
    comes so that it never blocks on a full terminal."""

    def __init__(self, args, cwd, command=(str(EXE),)):
        master, child_end = pty.openpty()
        size = struct.pack("HHHH", 24, 120, 0, 0)  # rows, columns: tqdm draws nothing in 0 x 0
        fcntl.ioctl(child_end, termios.TIOCSWINSZ, size)
        env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
        self.proc = subprocess.Popen([*command, *args], cwd=cwd, stdin=subprocess.DEVNULL,
                                     stdout=child_end, stderr=child_end, env=env)
        os.close(child_end)
        self.master, self.output, self.closed = master, b"", threading.Event()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        while True:
            ready, _, _ = select.select([self.master], [], [], 0.5)
            try:
                data = os.read(self.master, 65536) if ready else b""
            except OSError:  # the command closed the terminal
                break
            if ready and not data:
                break
            self.output += data
        self.closed.set()

    def wait_for(self, text, timeout=120):
        deadline = time.time() + timeout
        while text.encode() not in self.output:
            assert time.time() < deadline and self.proc.poll() is None, self.text()
            time.sleep(0.02)

    def finish(self, timeout=120):
        code = self.proc.wait(timeout=timeout)
        self.closed.wait(10)
        os.close(self.master)
        return code

    def text(self):
        return self.output.decode(errors="replace")


def children(pid):
    """Processes whose parent is ``pid``, with their command lines (Linux /proc)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
                cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            if int(stat.rpartition(")")[2].split()[1]) == pid:
                found[int(entry.name)] = cmdline
    return found


def alive(pid):
    """Running and not a zombie (a killed orphan may wait for its reaper)."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except OSError:
        return False


def wait_gone(pid, timeout=15):
    deadline = time.time() + timeout
    while alive(pid) and time.time() < deadline:
        time.sleep(0.1)
    return not alive(pid)


def worker_of(proc, timeout=120):
    deadline = time.time() + timeout
    while time.time() < deadline:
        workers = [p for p, cmd in children(proc.pid).items() if "spawn_main" in cmd]
        if workers:
            return workers[0]
        time.sleep(0.1)
    raise AssertionError("no worker process started")


# --- Part 4: one bad member does not abort a sweep ------------------------------------------

@pytest.mark.parametrize("launcher", ["batched", "basic"])  # joblib: test_sweeps.py
def test_a_member_whose_plan_does_not_tile_fails_alone(tmp_path, launcher):
    result, root = sweep(tmp_path, launcher, f"hydra/launcher={launcher}", "sim.t_final=0.2",
                         "sim.dt=0.001,20", "controller=pd", METRICS)
    assert result.returncode == 1, result.stderr
    assert "1 of 2 members failed" in result.stdout + result.stderr
    rows = {r["sim.dt"]: r for r in summary_rows(root)}
    assert rows[0.001]["status"] == "ok" and rows[0.001]["t_end"] == pytest.approx(0.2)
    assert rows[20.0]["status"] == "failed"
    assert "sim.t_final: must be a whole multiple of sim.dt = 20, got 0.2" in rows[20.0]["error"]


def test_members_whose_folders_cannot_be_written_fail_alone(tmp_path):
    """Member 1's folder is taken by a file, member 2's timeseries.parquet by a folder: both
    fail with the I/O error (member 2 in its metrics.json), the others are written."""
    root = tmp_path / "multirun" / "blocked"
    root.mkdir(parents=True)
    (root / "1").write_text("a file where the member's folder should go")
    (root / "2" / "timeseries.parquet").mkdir(parents=True)
    result, _ = sweep(tmp_path, "blocked", "controller=pd", "gains.Kv=10,20,30,40",
                      "sim.t_final=0.2", "record.sinks=[parquet,metrics]")
    output = result.stdout + result.stderr
    assert result.returncode == 1, output
    assert "member #1 (controller=pd gains.Kv=20" in output and "Not a directory" in output
    rows = {r["gains.Kv"]: r for r in summary_rows(root)}
    assert rows[10.0]["status"] == rows[40.0]["status"] == "ok"
    assert rows[30.0]["status"] == "failed"
    assert "its run folder could not be written" in rows[30.0]["error"]
    assert "Is a directory" in rows[30.0]["error"]
    for member in ("0", "3"):
        assert pq.read_table(root / member / "timeseries.parquet").num_rows == 21
    assert metrics_of(root / "3")["rms_e"] < metrics_of(root / "0")["rms_e"]  # Kv 40 vs 10


def _built_members(tmp_path, gains, controller="pd"):
    from nnfbctl.commands.sweep.members import Member, Phase
    from nnfbctl.config.build import build, config_text, job_config
    from nnfbctl.config.compose import compose

    members = []
    for i, kv in enumerate(gains):
        job = job_config(compose([f"controller={controller}", f"gains.Kv={kv}",
                                  "sim.t_final=0.2", METRICS]))
        m = Member(i, [f"gains.Kv={kv}"])
        m.setup, m.config_yaml, m.out_dir = build(job), config_text(job), tmp_path / str(i)
        m.phase = Phase.BUILT
        members.append(m)
    return members


def _stacking_fails(monkeypatch, fails):
    """Make stacking a batch of members raise where ``fails(items)``; count the attempts."""
    import nnfbctl.engine.simulate as engine

    original, attempts = engine.stack_components, []

    def stack(items):
        if fails(items):
            attempts.append(len(items))
            raise OverflowError("value out of range for the batch")
        return original(items)

    monkeypatch.setattr(engine, "stack_components", stack)
    return attempts


def test_a_member_that_breaks_its_chunk_is_isolated(tmp_path, monkeypatch):
    """The chunk holding a member whose components cannot be batched is retried member by
    member: that member fails with the error, the others are simulated and written."""
    from nnfbctl.commands.sweep.groups import run_share

    bad_gain = 13.5

    def holds_bad_gain(items):
        return any(np.any(np.asarray(getattr(item, "Kv", 0)) == bad_gain) for item in items)

    attempts = _stacking_fails(monkeypatch, holds_bad_gain)
    members = _built_members(tmp_path, (10, bad_gain, 20, 30))
    results, _ = run_share(members, {}, False, 4)
    statuses = [metrics_of(m.out_dir)["status"] for m in members]
    assert statuses == ["ok", "failed", "ok", "ok"]
    assert attempts == [4, 1]  # the chunk, then the bad member alone
    assert "value out of range" in metrics_of(members[1].out_dir)["error"]
    assert results[1][0]["status"] == "failed" and "member #1" in results[1][1]
    assert results[1][0]["error"] == metrics_of(members[1].out_dir)["error"]
    errors = [metrics_of(m.out_dir)["rms_e"] for m in (members[0], members[2], members[3])]
    assert errors == sorted(errors, reverse=True)  # a larger Kv tracks better


def test_an_error_of_the_whole_structure_is_not_retried_member_by_member(tmp_path, monkeypatch):
    """Every member of the failed chunk failing alone with the chunk's error: the rest of the
    group shares it and is marked failed without being tried."""
    from nnfbctl.commands.sweep.groups import run_share

    attempts = _stacking_fails(monkeypatch, lambda items: True)
    members = _built_members(tmp_path, (10, 20, 30, 40, 50, 60))
    run_share(members, {}, False, 2)
    assert attempts == [2, 1, 1]
    for m in members:
        metrics = metrics_of(m.out_dir)
        assert metrics["status"] == "failed" and "value out of range" in metrics["error"]


# --- the summary ---------------------------------------------------------------------------

def test_an_integer_beyond_int64_in_an_override_is_a_float_column(tmp_path):
    result, root = sweep(tmp_path, "huge", "controller=pd", "gains.Kv=1,100000000000000000000000",
                         "sim.t_final=0.2", METRICS)
    assert result.returncode == 0, result.stderr
    assert "Warning" not in result.stderr
    table = pq.read_table(root / "summary.parquet")
    assert str(table.schema.field("gains.Kv").type) == "double"
    assert table.column("gains.Kv").to_pylist() == [1.0, 1e23]


@pytest.mark.parametrize("written, read", [
    ("1e-300", 1e-300),  # a number for Hydra; YAML 1.1 takes it for text
    ("2E+3", 2000.0),
    ("20", 20.0),
])
def test_a_swept_number_is_a_number_column_as_hydra_reads_it(tmp_path, written, read):
    """The summary reads each member's overrides with Hydra's grammar (which ran the sweep),
    not YAML's: a column of numbers is a float column; a quoted value stays text."""
    import json

    from nnfbctl.commands.sweep.summary import collect, to_table

    folders = []
    for i, value in enumerate(("5", written, '"abc"')):
        member = tmp_path / str(i)
        (member / ".hydra").mkdir(parents=True)
        (member / ".hydra" / "overrides.yaml").write_text(
            f"- gains.Lam={value}\n- +note={value}\n")
        (member / "metrics.json").write_text(json.dumps({"status": "ok"}))
        folders.append(member)
    table = to_table(collect(folders[:2]))
    assert str(table.schema.field("gains.Lam").type) == "double"
    assert table.column("gains.Lam").to_pylist() == [5.0, read]
    assert table.column("note").to_pylist() == [5.0, read]
    mixed = to_table(collect(folders))
    assert mixed.column("gains.Lam").to_pylist()[2] == '"abc"'


def test_a_number_beyond_a_float_makes_a_text_column():
    from nnfbctl.commands.sweep.summary import to_table

    huge = 10 ** 400
    table = to_table([{"gains.Kv": 1}, {"gains.Kv": huge}, {"gains.Kv": None}])
    assert str(table.schema.field("gains.Kv").type) == "string"
    assert table.column("gains.Kv").to_pylist() == ["1", str(huge), None]


def test_a_summary_that_cannot_be_written_is_an_error(tmp_path):
    """The place of the summary is taken by a folder: the sweep stops at its start (where the
    earlier summary is removed) with one line naming the file, before any member runs."""
    root = tmp_path / "multirun" / "nosummary"
    (root / "summary.parquet").mkdir(parents=True)
    result, _ = sweep(tmp_path, "nosummary", "controller=pd", "gains.Kv=10,20",
                      "sim.t_final=0.2", METRICS)
    assert result.returncode == 1, result.stderr
    errors = [line for line in result.stderr.splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and errors[0].startswith("nnfb: error: I/O error on ") and (
        "summary.parquet: Is a directory" in errors[0]), result.stderr
    assert "Traceback" not in result.stderr and "UserWarning" not in result.stderr
    assert not (root / "0").exists()


# --- Part 5: work kept on faults ----------------------------------------------------------

LONG_SWEEP = ["gains.Kv=range(10,30,2)", "sim.t_final=60", METRICS,
              "hydra.launcher.chunk_size=2"]


def test_sigkill_keeps_the_members_of_finished_chunks(tmp_path):
    """Folders are written as each chunk finishes: SIGKILL after the first chunk leaves its
    members complete and readable."""
    root = tmp_path / "multirun" / "killed"
    proc = subprocess.Popen([str(EXE), "run", "-m", "hydra.sweep.dir=multirun/killed",
                             *LONG_SWEEP], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    first_chunk = [root / "0" / "metrics.json", root / "1" / "metrics.json"]
    deadline = time.time() + 120
    while not all(p.exists() for p in first_chunk):
        assert time.time() < deadline and proc.poll() is None, "the first chunk never finished"
        time.sleep(0.01)
    time.sleep(0.5)  # a fraction of the chunks still to simulate
    assert proc.poll() is None and not (root / "9" / "metrics.json").exists()
    proc.kill()
    proc.wait(timeout=30)
    for member in (root / "0", root / "1"):
        metrics = metrics_of(member)
        assert metrics["status"] == "ok" and metrics["t_end"] == pytest.approx(60)
        assert (member / ".hydra" / "config.yaml").read_text()
        assert (member / ".hydra" / "overrides.yaml").read_text().startswith("- gains.Kv=")
    assert not (root / "9" / "metrics.json").exists()
    assert not (root / "summary.parquet").exists()
    # the member list was written when the sweep started: summary rebuilds from disk and marks
    # what the kill left unfinished, ls counts every planned member
    summary = nnfb_here("summary", "multirun/killed", cwd=tmp_path)
    assert summary.returncode == 0, summary.stderr
    planned = len(range(10, 30, 2))  # LONG_SWEEP's members
    lines = [line for line in summary.stdout.splitlines() if line[:1].isdigit()]
    assert len(lines) == planned, summary.stdout
    finished = sum((root / str(i) / "metrics.json").exists() for i in range(planned))
    assert sum("missing" in line for line in lines) == planned - finished > 0
    listing = nnfb_here("ls", cwd=tmp_path)
    assert f"sweep of {planned} ({planned - finished} missing)" in listing.stdout, listing.stdout


WORKER_SWEEP = ["gains.Kv=range(10,26)", "sim.t_final=60", METRICS,
                "hydra.launcher.chunk_size=1", "hydra.launcher.workers=2"]


def test_sigterm_stops_a_sweep_and_its_worker_like_ctrl_c(tmp_path):
    """SIGTERM to a sweep's main process: the main process and its worker stop within a
    segment, every member has a metrics.json (finished or interrupted), the summary counts them,
    the exit status is 143, and no worker outlives the command."""
    term = Terminal(["run", "-m", "hydra.sweep.dir=multirun/term", *WORKER_SWEEP], tmp_path)
    worker = worker_of(term.proc)
    term.wait_for("sweep:")  # the progress bar: members are being simulated
    term.proc.send_signal(signal.SIGTERM)
    assert term.finish() == 143, term.text()
    assert wait_gone(worker, timeout=5), "the worker outlived the sweep"
    root = tmp_path / "multirun" / "term"
    statuses = [metrics_of(root / str(i))["status"] for i in range(16)]
    assert "interrupted" in statuses and set(statuses) <= {"ok", "interrupted"}, statuses
    assert "interrupted" in statuses[8:], statuses  # the worker's share (8..15) stopped too
    assert len(summary_rows(root)) == 16
    assert "members did not finish" in term.text()


def test_a_worker_dies_with_its_killed_parent(tmp_path):
    proc = subprocess.Popen([str(EXE), "run", "-m", "hydra.sweep.dir=multirun/orphan",
                             *WORKER_SWEEP], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    worker = worker_of(proc)
    time.sleep(1)
    proc.kill()
    proc.wait(timeout=30)
    assert wait_gone(worker), "the worker kept running after its parent was killed"


def test_a_stop_signal_while_waiting_for_a_worker_asks_it_to_stop_and_waits_on():
    from nnfbctl.commands.sweep.workers import share_result

    class Future:
        calls = 0

        def result(self):
            self.calls += 1
            if self.calls == 1:
                raise KeyboardInterrupt
            return "the worker's results"

    stop, future = threading.Event(), Future()
    assert share_result(future, stop) == "the worker's results"
    assert stop.is_set() and future.calls == 2


def test_sigterm_stops_a_single_run_like_ctrl_c(tmp_path):
    term = Terminal(["run", "sim.t_final=3000", "record.sinks=[parquet,metrics]",
                     "hydra.run.dir=outputs/term"], tmp_path)
    term.wait_for("simulating:")  # the progress bar of the segments
    term.proc.send_signal(signal.SIGTERM)
    assert term.finish() == 143, term.text()
    metrics = metrics_of(tmp_path / "outputs" / "term")
    assert metrics["status"] == "interrupted" and 0 < metrics["t_end"] < 3000
    table = pq.read_table(tmp_path / "outputs" / "term" / "timeseries.parquet")
    assert table.num_rows == round(metrics["t_end"] / 0.01) + 1


SIGNAL_WHILE_WRITING = """
import os, signal, sys
import nnfbctl.record.parquet as parquet

original, sent = parquet.write_timeseries, []

def write_then_signal(*args):
    original(*args)
    if not sent:
        sent.append(True)
        os.kill(os.getpid(), int(os.environ["SIGNAL"]))

parquet.write_timeseries = write_then_signal
from nnfbctl.commands.cli import main
sys.exit(main(sys.argv[1:]))
"""


def run_signalled_while_writing(tmp_path, signum, *args):
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    return subprocess.run([sys.executable, "-c", SIGNAL_WHILE_WRITING, *args], cwd=tmp_path,
                          env={**env, "SIGNAL": str(int(signum))}, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_stop_signal_while_writing_completes_the_run_folder(tmp_path, signum, status):
    """The signal comes after timeseries.parquet is written and before metrics.json: the
    folder is completed first, then the command stops and says so."""
    result = run_signalled_while_writing(tmp_path, signum, "run", "controller=pd",
                                         "sim.t_final=0.2", "record.sinks=[parquet,metrics]",
                                         "hydra.run.dir=outputs/w")
    assert result.returncode == status, result.stderr
    assert ("nnfb: interrupted while the outputs were written; they were completed first"
            in result.stderr)
    folder = tmp_path / "outputs" / "w"
    assert metrics_of(folder)["status"] == "ok"
    assert pq.read_table(folder / "timeseries.parquet").num_rows == 21


def test_ctrl_c_while_a_sweep_writes_completes_that_folder(tmp_path):
    result = run_signalled_while_writing(
        tmp_path, signal.SIGINT, "run", "-m", "hydra.sweep.dir=multirun/w", "controller=pd",
        "gains.Kv=10,20,30", "sim.t_final=0.2", "record.sinks=[parquet,metrics]",
        "hydra.launcher.chunk_size=1")
    assert result.returncode == 130, result.stderr
    root = tmp_path / "multirun" / "w"
    assert metrics_of(root / "0")["status"] == "ok"
    assert pq.read_table(root / "0" / "timeseries.parquet").num_rows == 21
    assert [metrics_of(root / i)["status"] for i in ("1", "2")] == ["interrupted"] * 2
    assert [r["status"] for r in summary_rows(root)] == ["ok", "interrupted", "interrupted"]


# --- the adaptive solver -------------------------------------------------------------------

def test_adaptive_run_stops_where_the_state_leaves_the_bound():
    """An unstable loop (a spring pushing away, y'' + 4 y' - 29 y = ... under weak PD): DOP853
    stops where the state leaves the bound, within the logging block where the fixed-step run
    saw it leave, and keeps the samples before it."""
    from nnfbctl.controllers.classical.pd import PD
    from nnfbctl.engine.adaptive import simulate_adaptive
    from nnfbctl.engine.simulate import simulate
    from nnfbctl.plants.linear2 import Linear2
    from nnfbctl.references.sinusoid import Sinusoid

    components = Linear2.create(a2=-30.0), PD.create(jnp.eye(1), jnp.eye(1)), Sinusoid.lewis()
    bound = 1e3
    fixed = simulate(*components, t_final=5.0, bound=bound)
    adaptive = simulate_adaptive(*components, t_final=5.0, bound=bound, rtol=1e-8, atol=1e-8)
    assert fixed.status == adaptive.status == "diverged"
    assert 1 < fixed.t_diverged < 5
    assert fixed.t_diverged - 0.01 < adaptive.t_diverged <= fixed.t_diverged
    assert adaptive.n_samples == fixed.n_samples and adaptive.t[-1] < adaptive.t_diverged
    speed = np.abs(adaptive["qdot"])
    assert speed.max() <= bound and speed.max() > 0.9 * bound


def test_interrupted_adaptive_run_keeps_the_samples_computed(monkeypatch):
    """Ctrl-C inside the solver: the samples computed so far are kept, equal to those of the
    run left alone, and the run is marked interrupted."""
    import nnfbctl.engine.adaptive as adaptive_module
    from nnfbctl.controllers.nn.lewis_nn import LewisNN
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.sinusoid import Sinusoid

    components = (TwoLinkArm.create(), LewisNN.create(20 * jnp.eye(2), 5 * jnp.eye(2)),
                  Sinusoid.lewis())
    whole = adaptive_module.simulate_adaptive(*components, t_final=1.0, rtol=1e-8, atol=1e-8)
    original = adaptive_module.flat_right_hand_side

    def interrupted_after(*args):
        f, y0, unravel = original(*args)
        calls = []

        def counted(t, y):
            calls.append(t)
            if len(calls) == whole.info["nfev"] // 2:
                raise KeyboardInterrupt
            return f(t, y)

        return counted, y0, unravel

    monkeypatch.setattr(adaptive_module, "flat_right_hand_side", interrupted_after)
    part = adaptive_module.simulate_adaptive(*components, t_final=1.0, rtol=1e-8, atol=1e-8)
    assert part.status == "interrupted"
    assert 10 < part.n_samples < whole.n_samples
    np.testing.assert_array_equal(part.t, whole.t[:part.n_samples])
    for name in ("q", "tau", "W_norm"):
        np.testing.assert_array_equal(part[name], whole[name][:part.n_samples])


@pytest.mark.parametrize("launcher", ["batched", "basic"])
def test_a_sweep_without_the_metrics_sink_reports_its_members_ok(tmp_path, launcher):
    result = nnfb("run", "-m", f"hydra/launcher={launcher}", "hydra.sweep.dir=sweep",
                  "gains.Kv=10,20", "sim.t_final=0.2", "record.sinks=[parquet]", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "(2 members: 2 ok)" in result.stdout + result.stderr


def test_a_run_that_keeps_nothing_is_refused(tmp_path):
    result = nnfb("run", "record.sinks=[]", "sim.t_final=0.2", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.startswith("nnfb: error: record.sinks: empty: the run would keep "
                                    "nothing")


def test_a_single_run_into_a_running_sweeps_member_folder_is_refused(tmp_path):
    from nnfbctl.commands.run_folder import FolderLock

    lock = FolderLock(tmp_path / "sweep", "hydra.sweep.dir").acquire()  # as a running sweep
    try:
        result = nnfb("run", "hydra.run.dir=sweep/3", "sim.t_final=0.2", cwd=tmp_path)
    finally:
        lock.release()
    assert result.returncode == 2, result.stderr
    assert "sweep/3 is inside the folder of a running sweep (sweep)" in result.stderr
    assert not (tmp_path / "sweep" / "3").exists()
    after = nnfb("run", "hydra.run.dir=sweep/3", "sim.t_final=0.2", cwd=tmp_path)
    assert after.returncode == 0, after.stderr  # the sweep has ended: the folder is free
