"""I/O reliability from the command line: a file under its final name is complete (a full disk,
a writer leaving a truncated file), a refused or failing run leaves a folder as it found it,
two runs never share a folder, and a sweep folder used again summarizes the new sweep only."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from conftest import nnfb

SINK_FILES = ("timeseries.parquet", "recording.rrd", "metrics.json")
SHORT = ("sim.t_final=0.2",)

@pytest.fixture
def faulty_nnfb(monkeypatch):
    """``faulty_nnfb(TARGET, FAULT, *ARGS, cwd)``: ``nnfb run ARGS`` (in this process) with a
    fault in the file named TARGET, applied where its sink's check reads it back: FAULT
    ``truncate`` cuts the file's last byte (a writer that silently stopped just short of the
    end), ``enospc`` raises the error of a full disk."""
    import errno

    import nnfbctl.record.atomic as atomic
    import nnfbctl.record.metrics as metrics
    import nnfbctl.record.parquet as parquet
    import nnfbctl.record.rerun_recording as rerun_recording

    atomic_path = atomic.atomic_path

    def run(target, fault, *args, cwd):
        def with_fault(verify):
            def check(tmp):
                if fault == "truncate":
                    with open(tmp, "r+b") as f:
                        f.truncate(tmp.stat().st_size - 1)
                else:
                    raise OSError(errno.ENOSPC, "No space left on device")
                if verify is not None:
                    verify(tmp)
            return check

        def faulty_atomic_path(path, verify=None, files=None):
            if files is not None and Path(path).name == target:
                verify = with_fault(verify)
            return atomic_path(path, verify, files)

        for module in (atomic, metrics, parquet, rerun_recording):
            monkeypatch.setattr(module, "atomic_path", faulty_atomic_path)
        try:
            return nnfb("run", *args, cwd=cwd)
        finally:
            monkeypatch.undo()

    return run


def error_line(result):
    """The one line of stderr, which must start with ``nnfb: error: ``."""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("nnfb: error: "), result.stderr
    return lines[0].removeprefix("nnfb: error: ")


def temporary_files(root):
    return [p for p in Path(root).rglob("*") if ".tmp-" in p.name]


def snapshot(folder):
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(Path(folder).rglob("*")) if p.is_file()}


# -- a file under its final name is complete ---------------------------------------------------

@pytest.mark.parametrize("target,fault", [
    ("timeseries.parquet", "truncate"), ("recording.rrd", "truncate"),
    ("metrics.json", "truncate"), ("recording.rrd", "enospc")])
def test_a_sink_not_confirmed_fails_the_run_and_leaves_nothing(tmp_path, faulty_nnfb, target,
                                                               fault):
    result = faulty_nnfb(target, fault, *SHORT, "hydra.run.dir=run", cwd=tmp_path)
    assert result.returncode == 1, result.stderr
    reason = "No space left on device" if fault == "enospc" else "incomplete when read back ("
    assert error_line(result).startswith(f"cannot write {target} in run: {reason}")
    assert not (tmp_path / "run").exists()  # created by the run: removed, sinks and all
    assert not temporary_files(tmp_path)


def test_a_summary_not_confirmed_fails_the_sweep(tmp_path, faulty_nnfb):
    result = faulty_nnfb("summary.parquet", "truncate", "-m", "controller=pd,nn", *SHORT,
                         "record.sinks=[metrics]", "hydra.sweep.dir=multirun/s", cwd=tmp_path)
    assert result.returncode == 1, result.stderr
    assert error_line(result).startswith("the sweep summary was not written: cannot write "
                                         "summary.parquet in multirun/s: incomplete when read "
                                         "back (")
    root = tmp_path / "multirun" / "s"
    assert not (root / "summary.parquet").exists() and not temporary_files(tmp_path)
    assert all(json.loads((root / m / "metrics.json").read_text())["status"] == "ok"
               for m in ("0", "1"))
    assert not (root / ".nnfb.lock").exists()


@pytest.fixture
def small_disk(tmp_path):
    """A 160 KB tmpfs: room for Hydra's files and a short run's Parquet file, not for its
    recording."""
    mount = tmp_path / "disk"
    mount.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=160k", "tmpfs", str(mount)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip()}")
    yield mount
    subprocess.run(["umount", str(mount)], check=True)


@pytest.mark.parametrize("args,target", [
    (("sim.t_final=4",), "recording.rrd"),  # 69 KB of Parquet fit, 218 KB of recording do not
    (("sim.t_final=20", "record.sinks=[parquet,metrics]"), "timeseries.parquet"),  # 320 KB
])
def test_a_full_disk_fails_the_run_with_one_line_and_no_file(tmp_path, small_disk, args, target):
    mine = small_disk / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("the user's\n")
    for folder in ("new", "mine"):
        result = nnfb("run", *args, f"hydra.run.dir=disk/{folder}", cwd=tmp_path)
        assert result.returncode == 1, result.stderr
        assert error_line(result) == (f"cannot write {target} in disk/{folder}: "
                                      "No space left on device")
        assert not temporary_files(small_disk)
    assert not (small_disk / "new").exists()
    assert snapshot(mine) == {"notes.txt": b"the user's\n"}
    result = nnfb("run", *SHORT, "record.sinks=[metrics]", "hydra.run.dir=disk/mine",
                  cwd=tmp_path)  # the space is free again: a run that fits is written
    assert result.returncode == 0, result.stderr
    assert json.loads((mine / "metrics.json").read_text())["status"] == "ok"


def test_a_sweep_onto_a_full_disk_names_the_file_and_leaves_no_empty_one(tmp_path, small_disk):
    """Hydra's sweeper writes ``multirun.yaml`` before any member: on a full disk it was left
    empty under its name and the error named no file. Then, with room for a little, each
    member that does not fit fails naming its file, and the summary that does not fit too."""
    filler = small_disk / "filler"
    filler.write_bytes(b"\0" * (160 * 1024 - 4096))
    sweep = ("-m", "gains.Kv=10,20,30", *SHORT)
    result = nnfb("run", *sweep, "hydra.sweep.dir=disk/full", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result) == "cannot write multirun.yaml in disk/full: No space left on device"
    assert not (small_disk / "full").exists() and not temporary_files(small_disk)
    filler.write_bytes(b"\0" * (160 * 1024 - 40 * 1024))
    result = nnfb("run", *sweep, "hydra.sweep.dir=disk/some", cwd=tmp_path)
    assert result.returncode == 1
    assert "cannot write" in result.stderr and "No space left on device" in result.stderr
    empty = [p for p in small_disk.rglob("*") if p.is_file() and p.stat().st_size == 0]
    assert not empty and not temporary_files(small_disk)


def test_a_design_sweep_onto_a_full_disk_designs_what_fits_and_fails_the_rest(tmp_path,
                                                                             small_disk):
    """One I/O failure used to end ``nnfb design -m``: Hydra writes a member's job files before
    the member runs, outside the part of its job that records a failure. On a 160 KB disk the
    first member's design folder fits; each later one fails naming its file (a design output or
    one of Hydra's job files), the sweep goes on to its last member and ends with one line and
    exit 1; a job log that cannot be written says so once, without a traceback."""
    tolerances = "method.tol=1e-8,1e-9,1e-10,1e-11,1e-12,1e-13"
    result = nnfb("design", "-m", "plant=linear", "method=kleinman", tolerances,
                  "hydra.sweep.dir=disk/s", cwd=tmp_path)
    assert result.returncode == 1, result.stderr
    out = result.stdout + result.stderr
    assert json.loads((small_disk / "s" / "0" / "design.json").read_text())["status"] == (
        "converged")
    failed = re.findall(r"member \S+/s/(\d) failed: cannot write (\S+) in disk/s/\S+: No space "
                        r"left on device", out)
    assert [member for member, _ in failed] == ["1", "2", "3", "4", "5"], out
    names = {name for _, name in failed}
    assert "convergence.png" in names and names & {"config.yaml", "hydra.yaml", "overrides.yaml"}
    assert "design sweep: disk/s (6 members: 1 converged, 5 failed)" in out
    assert "5 of 6 design members failed" in out
    assert "Traceback" not in out and "Logging error" not in out
    assert not temporary_files(small_disk)


def test_figures_of_a_run_on_a_read_only_disk_are_refused_before_drawing(tmp_path,
                                                                         monkeypatch):
    """``nnfb animate`` and ``nnfb plot`` of a run whose folder became read-only (a mounted
    archive), into the run folder or beside it with ``-o``: one line naming the file and the
    system's reason, exit 2, before any frame is drawn; the run is left as it was (root, to
    whom permissions do not apply, is refused by a read-only mount as anyone)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)]).returncode:
        pytest.skip("cannot mount a tmpfs here")
    try:
        assert nnfb("run", *SHORT, "hydra.run.dir=disk/run", cwd=tmp_path).returncode == 0
        before = snapshot(disk / "run")
        subprocess.run(["mount", "-o", "remount,ro", str(disk)], check=True)
        import nnfbctl.record.figures as figures

        def no_drawing():
            raise AssertionError("a figure was drawn before its file was known writable")

        monkeypatch.setattr(figures, "pyplot", no_drawing)
        for command, target in ((["animate", "disk/run"], "disk/run/animation.gif"),
                                (["animate", "disk/run", "-o", "disk/new/a.gif"],
                                 "disk/new/a.gif"),
                                (["plot", "disk/run", "-o", "disk/figure.png"],
                                 "disk/figure.png")):
            result = nnfb(*command, cwd=tmp_path)
            assert result.returncode == 2, result.stderr
            assert error_line(result) == f"-o: cannot write {target}: Read-only file system"
        assert snapshot(disk / "run") == before
    finally:
        subprocess.run(["umount", str(disk)], check=True)


def test_other_io_errors_read_as_such(tmp_path):
    (tmp_path / "afile").write_text("")
    result = nnfb("run", *SHORT, "hydra.run.dir=afile/run", cwd=tmp_path)
    assert result.returncode == 1
    assert error_line(result) == "I/O error on afile/run: Not a directory"


# -- a run leaves a folder it did not create as it was -----------------------------------------

def test_a_refused_run_keeps_a_folder_it_did_not_create_and_the_user_files(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me\n")
    result = nnfb("run", "plant.m1=-1", "hydra.run.dir=mine", cwd=tmp_path)
    assert result.returncode == 2
    assert error_line(result).startswith("plant.m1: must be > 0")
    assert snapshot(mine) == {"notes.txt": b"keep me\n"}
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]  # no .hydra, no lock


def test_a_refused_run_removes_the_folders_it_created(tmp_path):
    result = nnfb("run", "plant.m1=-1", "hydra.run.dir=new/deeper/run", cwd=tmp_path)
    assert result.returncode == 2
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("failure", ["refused", "write fails"])
def test_a_failing_run_into_a_finished_run_leaves_it_as_it_was(tmp_path, faulty_nnfb,
                                                               failure):
    first = nnfb("run", *SHORT, "hydra.run.dir=run", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = snapshot(tmp_path / "run")
    assert set(SINK_FILES) <= set(before) and ".hydra/config.yaml" in before
    if failure == "refused":
        second = nnfb("run", *SHORT, "plant.m1=-1", "hydra.run.dir=run", cwd=tmp_path)
        assert second.returncode == 2
    else:  # the last sink fails after the others were written under temporary names
        second = faulty_nnfb("metrics.json", "truncate", "sim.t_final=0.3", "gains.Kv=30",
                             "hydra.run.dir=run", cwd=tmp_path)
        assert second.returncode == 1
    error_line(second)
    assert snapshot(tmp_path / "run") == before


def test_a_run_into_a_finished_run_replaces_all_its_outputs(tmp_path):
    first = nnfb("run", "sim.t_final=0.4", "hydra.run.dir=run", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    run = tmp_path / "run"
    (run / ".nnfb.lock").write_text("999999\n")  # left by a killed run: holds no lock
    second = nnfb("run", *SHORT, "record.sinks=[metrics]", "hydra.run.dir=run", cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert sorted(p.name for p in run.iterdir()) == [".hydra", "app.log", "metrics.json"]
    assert json.loads((run / "metrics.json").read_text())["t_end"] == pytest.approx(0.2)
    assert "sim.t_final=0.2" in (run / ".hydra" / "overrides.yaml").read_text()


# -- one run per folder ------------------------------------------------------------------------

def test_a_second_run_into_a_folder_in_use_is_refused_and_touches_nothing(tmp_path):
    exe = Path(sys.executable).with_name("nnfb")
    first = subprocess.Popen([str(exe), "run", "sim.t_final=3000", "record.sinks=[metrics]",
                              "hydra.run.dir=outputs/x"], cwd=tmp_path, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    run = tmp_path / "outputs" / "x"
    try:
        deadline = time.time() + 120
        while not (run / ".hydra" / "overrides.yaml").exists() and time.time() < deadline:
            time.sleep(0.1)
        assert (run / ".nnfb.lock").read_text() == f"{first.pid}\n"
        before = snapshot(run / ".hydra")
        second = nnfb("run", "gains.Kv=30", "hydra.run.dir=outputs/x", cwd=tmp_path)
        assert second.returncode == 2
        assert error_line(second) == (f"hydra.run.dir: outputs/x is in use by another nnfb run "
                                      f"(pid {first.pid})")
        assert snapshot(run / ".hydra") == before
    finally:
        first.send_signal(signal.SIGINT)
        out, _ = first.communicate(timeout=120)
    assert first.returncode == 130, out
    assert not (run / ".nnfb.lock").exists()


def test_a_sweep_into_a_folder_in_use_is_refused(tmp_path):
    from nnfbctl.commands.run_folder import FolderLock

    root = tmp_path / "multirun" / "s"
    lock = FolderLock(root, "hydra.sweep.dir").acquire()
    try:
        result = nnfb("run", "-m", "controller=pd,nn", *SHORT, "hydra.sweep.dir=multirun/s",
                      cwd=tmp_path)
    finally:
        lock.release()
    assert result.returncode == 2
    assert error_line(result) == (f"hydra.sweep.dir: multirun/s is in use by another nnfb run "
                                  f"(pid {os.getpid()})")
    assert list(root.iterdir()) == []


# -- a sweep folder used again -----------------------------------------------------------------

@pytest.fixture(scope="module")
def earlier_sweep(tmp_path_factory):
    """A finished sweep of four members, 0-3, to be used again."""
    cwd = tmp_path_factory.mktemp("earlier")
    result = nnfb("run", "-m", "controller=pd,nn", "gains.Kv=10,20", *SHORT,
                  "record.sinks=[metrics]", "hydra.sweep.dir=multirun/s", cwd=cwd)
    assert result.returncode == 0, result.stderr
    assert len(pq.read_table(cwd / "multirun" / "s" / "summary.parquet")) == 4
    return cwd / "multirun"


@pytest.mark.parametrize("launcher", [
    (), ("hydra.launcher.large_sweep=1",), ("hydra/launcher=basic",),
    pytest.param(("hydra/launcher=joblib", "hydra.launcher.n_jobs=2"), marks=pytest.mark.full(
        "joblib's worker processes start for 3-5 s; the member list is written around any "
        "launcher's launch (sweep/summary.py), which make test checks here with Hydra's basic "
        "launcher")),
], ids=["batched", "batched-large", "basic", "joblib"])
def test_a_sweep_folder_used_again_summarizes_the_new_sweep_only(tmp_path, earlier_sweep,
                                                                 launcher):
    shutil.copytree(earlier_sweep, tmp_path / "multirun")
    result = nnfb("run", "-m", *launcher, "controller=pd", "gains.Kv=30,40", *SHORT,
                  "record.sinks=[metrics]", "hydra.sweep.dir=multirun/s", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    root = tmp_path / "multirun" / "s"
    assert (root / "3" / "metrics.json").exists()  # the earlier sweep's, not overwritten
    rows = pq.read_table(root / "summary.parquet").to_pylist()
    assert sorted((r["folder"], r["gains.Kv"]) for r in rows) == [
        ("multirun/s/0", 30.0), ("multirun/s/1", 40.0)]
    (root / "summary.parquet").unlink()  # rebuilt by `nnfb summary` from the member list
    shown = nnfb("summary", "multirun/s", cwd=tmp_path)
    assert shown.returncode == 0, shown.stderr
    assert shown.stdout.startswith("sweep: multirun/s  (2 members)")


def folder_state(folder):
    return {p.relative_to(folder): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_a_run_and_a_design_do_not_share_a_folder(tmp_path):
    """``nnfb design`` into a run's folder, and ``nnfb run`` into a design's, are refused and
    leave the folder as it was (their files would mix)."""
    assert nnfb("run", "hydra.run.dir=r", "sim.t_final=0.2", cwd=tmp_path).returncode == 0
    assert nnfb("design", "hydra.run.dir=d", cwd=tmp_path).returncode == 0
    before = {name: folder_state(tmp_path / name) for name in ("r", "d")}
    into_run = nnfb("design", "hydra.run.dir=r", cwd=tmp_path)
    into_design = nnfb("run", "hydra.run.dir=d", "sim.t_final=0.2", cwd=tmp_path)
    assert into_run.returncode == into_design.returncode == 2
    assert into_run.stderr.strip() == (
        "nnfb: error: hydra.run.dir: r holds a run (timeseries.parquet, metrics.json, "
        "recording.rrd); nnfb design writes into a folder of its own: choose another")
    assert into_design.stderr.strip().startswith(
        "nnfb: error: hydra.run.dir: d holds a design (design.json); nnfb run writes")
    assert {name: folder_state(tmp_path / name) for name in ("r", "d")} == before
    again = nnfb("run", "hydra.run.dir=r", "sim.t_final=0.2", cwd=tmp_path)
    assert again.returncode == 0, again.stderr  # a run into its own folder still replaces it
