"""What a user meets first: listings, defaults, messages, exit codes, the web viewer in a
browser, reproduction, tuning output, the docs' commands."""

import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml
from conftest import ROOT, nnfb, viewer_env

NNFB = Path(sys.executable).with_name("nnfb")


def run_ok(*args, cwd):
    result = nnfb(*args, cwd=cwd)
    assert result.returncode == 0, result.stdout + result.stderr
    return result


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    """A single run with every file (default folder name), then a sweep with recordings, then
    a later metrics-only sweep: the order in which a default "latest run" goes wrong."""
    cwd = tmp_path_factory.mktemp("ux")
    single = run_ok("run", "sim.t_final=0.3", cwd=cwd)
    time.sleep(0.05)
    recorded = run_ok("run", "-m", "gains.Kv=10,20", "sim.t_final=0.2",
                      "record.sinks=[rerun,metrics]", "hydra.sweep.dir=multirun/recorded",
                      cwd=cwd)
    time.sleep(0.05)
    run_ok("run", "-m", "gains.Kv=10,20,30", "sim.t_final=0.2", "record.sinks=[metrics]",
           "hydra.sweep.dir=multirun/metrics", cwd=cwd)
    (run,) = [p for p in (cwd / "outputs").glob("*/*") if p.is_dir()]
    return {"cwd": cwd, "run": run.relative_to(cwd), "single": single, "recorded": recorded}


def test_listing_commands_end_quietly_when_the_reader_goes(workspace):
    """``nnfb ls | head``: the reader closes the pipe; the command stops with 141 and no
    traceback."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        for args in (["-h"], ["list"], ["ls"], ["show"], ["summary"]):
            result = subprocess.run([str(NNFB), *args], cwd=workspace["cwd"], stdout=write_end,
                                    stderr=subprocess.PIPE, text=True, timeout=120)
            assert result.returncode == 141, (args, result.stderr)
            assert result.stderr == "", (args, result.stderr)
    finally:
        os.close(write_end)


def _recording_id(rrd):
    from rerun.chunk import RrdReader

    (entry,) = RrdReader(str(rrd)).recordings()
    return entry.recording_id


def test_recording_ids_name_the_folder_from_its_run_root(workspace):
    cwd, run = workspace["cwd"], workspace["run"]
    assert re.fullmatch(r"outputs/\d{4}-\d\d-\d\d/\d\d-\d\d-\d\d-\d+", str(run))
    assert _recording_id(cwd / run / "recording.rrd") == str(run)
    members = [_recording_id(cwd / "multirun" / "recorded" / m / "recording.rrd")
               for m in ("0", "1")]
    assert members == ["multirun/recorded/0", "multirun/recorded/1"]


def test_latest_run_default_is_the_latest_run_holding_the_file(workspace):
    from nnfbctl.commands.runs import resolve_run

    cwd, run = workspace["cwd"], workspace["run"]
    plot = nnfb("plot", cwd=cwd)
    assert plot.returncode == 0, plot.stderr
    assert f"figure: {run / 'figure.png'}" in plot.stdout
    assert resolve_run(base=cwd, needs="recording.rrd").parent.name == "recorded"
    show = nnfb("show", cwd=cwd)
    assert show.returncode == 0 and "run: multirun/metrics/" in show.stdout


def test_ls_shows_each_sweep_as_one_row_after_single_runs_too(workspace):
    ls = nnfb("ls", "-n", "3", cwd=workspace["cwd"])
    assert ls.returncode == 0, ls.stderr
    rows = [line.split() for line in ls.stdout.splitlines()[1:]]
    assert [r[0] for r in rows] == ["multirun/metrics", "multirun/recorded",
                                    str(workspace["run"])]
    assert rows[0][1:6] == ["twolink", "nn", "sweep", "of", "3"]
    assert rows[2][1:4] == ["twolink", "nn", "ok"]


@pytest.mark.parametrize("command", ["show", "plot", "view"])
def test_a_sweep_folder_given_as_a_run_points_to_summary(workspace, command):
    result = nnfb(command, "multirun/metrics", cwd=workspace["cwd"])
    assert result.returncode == 2
    assert result.stderr.strip() == (
        "nnfb: error: multirun/metrics is a sweep of 3 members, not a run; see: "
        "nnfb summary multirun/metrics (or give one member, e.g. multirun/metrics/0)")


def test_sweep_log_counts_members_not_jobs(workspace):
    out = workspace["recorded"].stdout + workspace["recorded"].stderr
    assert "sweep of 2 members, simulated in chunks of up to 64" in out
    assert re.search(r"2 members done in [0-9.]+ s \(1 vectorized simulation\)", out)
    assert "jobs" not in out.lower()


def test_readme_file_table_names_every_file_of_a_run(workspace):
    readme = (ROOT / "README.md").read_text()
    table = readme.split("The run folder holds:")[1].split("\n\n")[1]
    named = set(re.findall(r"^\| `([^`]+)`", table, flags=re.M))
    written = {p.name + ("/" if p.is_dir() else "")
               for p in (workspace["cwd"] / workspace["run"]).iterdir()}
    assert written <= named, written - named


def test_schema_group_is_neither_listed_nor_completed_and_still_types(tmp_path):
    help_text = run_ok("run", "--help", cwd=tmp_path).stdout
    groups = help_text.split("== Configuration groups")[1].split("== Config")[0]
    assert "sim: adaptive, euler, map, rk4" in groups and "schema" not in groups
    bin_dir = str(NNFB.parent)
    probe = (f'export PATH="{bin_dir}:$PATH"; eval "$(nnfb -sc install=bash)"; '
             'COMP_LINE="nnfb run s"; COMP_POINT=${#COMP_LINE}; COMP_CWORD=2; '
             'hydra_bash_completion; echo "${COMPREPLY[@]}"')
    out = subprocess.run(["bash", "-c", probe], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120)
    assert out.stdout.split() == ["sim.", "sim="], out.stderr
    typo = nnfb("run", "sim.dt=fast", cwd=tmp_path)
    assert typo.returncode == 2 and "sim.dt=fast" in typo.stderr and "Float" in typo.stderr


def test_a_diverged_single_run_exits_3_and_keeps_its_folder(tmp_path):
    """dt = 0.5 s is far beyond RK4's stability on this loop; one sample (t = 0) is logged
    before the divergence at the first logging block (t = 5 s)."""
    result = nnfb("run", "sim.dt=0.5", "record.sinks=[metrics]", "hydra.run.dir=outputs/d",
                  cwd=tmp_path)
    assert result.returncode == 3, result.stdout + result.stderr
    metrics = json.loads((tmp_path / "outputs/d/metrics.json").read_text())
    assert metrics["status"] == "diverged" and metrics["t_end"] == 0.0
    assert "RMS e over the final window: none (the run stopped before it)" in result.stdout
    assert "over the last 0 s" not in result.stdout


def test_final_window_is_reported_over_the_integrator_grid(tmp_path):
    """Samples every 50 x 0.01 s = 0.5 s, but the final metrics are taken at the integrator's
    rate: over the last 0.7 s, not over the two samples logged in it."""
    result = nnfb("run", "controller=pd", "sim.dt=0.01", "record.every=50", "sim.t_final=2",
                  "record.final_window=0.7", "record.sinks=[parquet,metrics]",
                  "hydra.run.dir=outputs/w", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    t = pq.read_table(tmp_path / "outputs/w/timeseries.parquet").column("t").to_numpy()
    in_window = t[t >= t[-1] - 0.7]
    assert list(in_window) == [1.5, 2.0]
    assert "RMS e over the last 0.7 s:" in result.stdout


def test_tune_takes_overrides_after_options_and_writes_its_folder(tmp_path):
    result = nnfb("tune", "controller=pd", "--params", "gains.Kv", "--steps", "3", "gains.Kv=5",
                  "--lr", "0.3", "sim.t_final=0.5", "record.final_window=0.2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    folder = tmp_path / re.search(r"tune folder: (\S+)", result.stdout).group(1)
    assert re.fullmatch(r"outputs/tune/\d{4}-\d\d-\d\d/[\d-]+",
                        str(folder.relative_to(tmp_path)))
    steps = pq.read_table(folder / "steps.parquet").to_pylist()
    printed = [float(line.split("J = ")[1].split()[0])
               for line in result.stdout.splitlines() if line.startswith("step")]
    assert [s["step"] for s in steps] == [1, 2, 3]
    assert [s["J"] for s in steps] == pytest.approx(printed, rel=1e-5)
    assert steps[0]["gains.Kv"] == 5.0  # the override after the options was applied
    best = yaml.safe_load((folder / "best.yaml").read_text())
    assert best["J"] == min(s["J"] for s in steps)
    kv = best["overrides"]["gains.Kv"]
    assert f"tuned overrides: gains.Kv={kv}" in result.stdout
    assert best["run"] == (f"nnfb run controller=pd sim.t_final=0.5 record.final_window=0.2 "
                           f"gains.Kv={kv}")
    assert "t_final: 0.5" in (folder / "config.yaml").read_text()
    refused = nnfb("tune", "controller=nope", "--steps", "1", cwd=tmp_path)
    assert refused.returncode == 2 and "controller=nope" in refused.stderr
    assert len(list((tmp_path / "outputs" / "tune").glob("*/*"))) == 1


def test_reproduce_reports_identical_and_the_differences(workspace, tmp_path):
    cwd, run = workspace["cwd"], workspace["run"]
    same = nnfb("reproduce", str(run), "-o", str(tmp_path / "again"), cwd=cwd)
    assert same.returncode == 0, same.stdout + same.stderr
    assert "metrics (timings excluded): identical" in same.stdout
    assert "timeseries.parquet: identical, bit for bit" in same.stdout
    record = json.loads((tmp_path / "again" / "reproduction.json").read_text())
    assert record["identical"] is True and record["reproduces"] == str(run)
    assert (tmp_path / "again" / ".hydra" / "config.yaml").read_text() == (
        cwd / run / ".hydra" / "config.yaml").read_text()

    tampered = tmp_path / "tampered"
    shutil.copytree(cwd / run, tampered)
    table = pq.read_table(tampered / "timeseries.parquet")
    e1 = table.column("e_1").to_numpy() + np.where(np.arange(table.num_rows) == 7, 2.5e-3, 0.0)
    table = table.set_column(table.column_names.index("e_1"), "e_1", pa.array(e1))
    pq.write_table(table, tampered / "timeseries.parquet")
    metrics = json.loads((tampered / "metrics.json").read_text())
    metrics["rms_e"] += 1.0
    (tampered / "metrics.json").write_text(json.dumps(metrics))
    differ = nnfb("reproduce", str(tampered), "-o", str(tmp_path / "third"), cwd=cwd)
    assert differ.returncode == 1, differ.stdout + differ.stderr
    assert re.search(r"^metrics \(timings excluded\): differ, by: rms_e 1$", differ.stdout, re.M)
    assert "1 columns differ, max abs difference: e_1 0.0025" in differ.stdout

    older = tmp_path / "older"  # made by an nnfb without one metric and one column of today's
    shutil.copytree(cwd / run, older)
    metrics = json.loads((older / "metrics.json").read_text())
    del metrics["max_r_norm_final"]
    (older / "metrics.json").write_text(json.dumps(metrics))
    table = pq.read_table(older / "timeseries.parquet")
    pq.write_table(table.drop_columns(["r_1"]), older / "timeseries.parquet")
    again = nnfb("reproduce", str(older), "-o", str(tmp_path / "fifth"), cwd=cwd)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "metrics this version adds (not compared): max_r_norm_final" in again.stdout
    assert "columns this version adds (not compared): r_1" in again.stdout

    no_config = tmp_path / "bare"
    no_config.mkdir()
    (no_config / "metrics.json").write_text("{}")
    refused = nnfb("reproduce", str(no_config), "-o", str(tmp_path / "fourth"), cwd=cwd)
    assert refused.returncode == 2 and "has no saved config" in refused.stderr
    assert not (tmp_path / "fourth").exists()

    broken = tmp_path / "broken"  # a saved config that no longer builds: refused, nothing left
    shutil.copytree(cwd / run, broken)
    config = broken / ".hydra" / "config.yaml"
    config.write_text(config.read_text().replace("t_final: ", "t_final: -", 1))
    refused = nnfb("reproduce", str(broken), "-o", str(tmp_path / "new" / "sixth"), cwd=cwd)
    assert refused.returncode == 2 and "sim.t_final: must be > 0" in refused.stderr
    assert not (tmp_path / "new").exists()


def test_reproduce_within_a_tolerance(workspace, tmp_path):
    """A folder that differs by round-off (as a batched sweep member does) is NOT identical bit
    for bit, and reproduces with ``--rtol``; a larger difference stays outside it."""
    cwd, run = workspace["cwd"], workspace["run"]
    close = tmp_path / "close"
    shutil.copytree(cwd / run, close)
    table = pq.read_table(close / "timeseries.parquet")
    e1 = table.column("e_1").to_numpy() * (1 + 1e-13)
    table = table.set_column(table.column_names.index("e_1"), "e_1", pa.array(e1))
    pq.write_table(table, close / "timeseries.parquet")
    metrics = json.loads((close / "metrics.json").read_text())
    metrics["rms_e"] *= 1 + 1e-14
    (close / "metrics.json").write_text(json.dumps(metrics))
    exact = nnfb("reproduce", str(close), "-o", str(tmp_path / "a"), cwd=cwd)
    assert exact.returncode == 1 and "NOT identical" in exact.stdout
    within = nnfb("reproduce", str(close), "-o", str(tmp_path / "b"), "--rtol", "1e-9", cwd=cwd)
    assert within.returncode == 0, within.stdout + within.stderr
    assert "timeseries.parquet: within rtol=1e-09, atol=0" in within.stdout
    assert json.loads((tmp_path / "b" / "reproduction.json").read_text())["rtol"] == 1e-9
    metrics["rms_e"] *= 1.01
    (close / "metrics.json").write_text(json.dumps(metrics))
    outside = nnfb("reproduce", str(close), "-o", str(tmp_path / "c"), "--rtol", "1e-9", cwd=cwd)
    assert outside.returncode == 1 and "NOT within rtol=1e-09" in outside.stdout
    assert re.search(r"differ, by: rms_e ", outside.stdout)
    refused = nnfb("reproduce", str(close), "--rtol", "-1", cwd=cwd)
    assert refused.returncode == 2
    assert refused.stderr.strip() == "nnfb: error: --rtol: must be a finite number >= 0, got -1"


def test_reproduce_refuses_a_folder_another_nnfb_is_writing(workspace, tmp_path):
    """Two reproductions (or a run) into one ``-o`` folder would mix their files."""
    from nnfbctl.commands.run_folder import FolderLock

    cwd, run = workspace["cwd"], workspace["run"]
    held = FolderLock(tmp_path / "busy", "hydra.run.dir").acquire()
    try:
        busy = nnfb("reproduce", str(run), "-o", str(tmp_path / "busy"), cwd=cwd)
    finally:
        held.release()
    assert busy.returncode == 2, busy.stdout + busy.stderr
    assert busy.stderr.strip() == (f"nnfb: error: --output: {tmp_path / 'busy'} is in use by "
                                   f"another nnfb run (pid {os.getpid()})")
    assert list((tmp_path / "busy").iterdir()) == []


def test_list_verbose_shows_whole_descriptions():
    text = " ".join(line.lstrip("#").strip() for line in
                    (ROOT / "experiments" / "adaptive_no_pe.yaml").read_text().splitlines()
                    if line.startswith("#") and not line.startswith("# @package"))
    short = nnfb("list", "experiment", cwd=ROOT).stdout
    line = next(x for x in short.splitlines() if x.strip().startswith("adaptive_no_pe"))
    assert line.endswith("...") and "(nnfb list experiment -v: whole descriptions)" in short
    full = nnfb("list", "experiment", "-v", cwd=ROOT).stdout
    block = re.split(r"\n  (?=\S)", full.split("  adaptive_no_pe\n")[1])[0]
    assert " ".join(block.split()) == " ".join(text.split())


def test_list_verbose_shows_each_key_with_its_default_and_comment():
    """The keys a user can set on an option, read from its file without starting JAX."""
    full = nnfb("list", "controller", "-v", cwd=ROOT).stdout
    block = full.split("\n  adaptive_lip\n")[1].split("\n  adaptive_robust\n")[0]
    keys = [line.split()[0] for line in block.splitlines() if line.startswith(" " * 8)]
    assert keys == ["Gamma:", "theta0:", "estimate_friction:"]
    assert re.search(r"^ {8}Gamma: 10\.0 +F of 000: scalar, per-parameter list or matrix$",
                     block, re.M)


def test_readme_and_bench_sweep_1000_members():
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from nnfbctl.evidence.bench import kv_sweep

    readme = (ROOT / "README.md").read_text()
    command = re.search(r'nnfb run -m "(gains\.Kv=range\([^"]+)" record.sinks=\[metrics\]\s+'
                        r"# (\d+) members", readme)
    parser = OverridesParser.create()
    values = list(parser.parse_override(command.group(1)).sweep_iterator())
    assert len(values) == int(command.group(2)) == 1000
    assert kv_sweep(1000) == command.group(1)
    for members in (20, 64, 1000):
        assert len(list(parser.parse_override(kv_sweep(members)).sweep_iterator())) == members


def test_optuna_sweep_log_has_no_alembic_lines_or_colour_codes(tmp_path):
    result = nnfb("run", "experiment=tune_pd_optuna", "sim.t_final=0.2",
                  "record.final_window=0.1", "hydra.sweeper.n_trials=2",
                  "hydra.sweeper.n_jobs=2", cwd=tmp_path,
                  process=True)  # Optuna's log handler keeps the stream of its first import
    out = result.stdout + result.stderr
    assert result.returncode == 0, out
    assert "A new study created" in out  # Optuna's own line, now without colour
    assert "alembic" not in out and "\x1b[" not in out


def test_jax_fork_warning_is_quiet_for_subprocesses_only(tmp_path):
    """Ray starts its processes through subprocess (fork, then exec at once): JAX's warning
    about os.fork() is silenced there, and still given for a bare os.fork()."""
    script = tmp_path / "fork.py"
    script.write_text(
        "import os, subprocess, sys\n"
        "import jax.numpy as jnp\n"
        "import nnfbctl\n"
        "from nnfbctl.commands.cli import quiet_libraries\n"
        "jnp.ones(3).block_until_ready()\n"
        "if sys.argv[1] == 'quiet':\n"
        "    quiet_libraries()\n"
        "    print('MARK-SUBPROCESS', file=sys.stderr, flush=True)\n"
        "subprocess.run(['true'], preexec_fn=lambda: None)\n"
        "if sys.argv[1] == 'quiet':\n"
        "    print('MARK-FORK', file=sys.stderr, flush=True)\n"
        "    if os.fork() == 0:\n"
        "        os._exit(0)\n"
        "    os.wait()\n")
    loud, quiet = (subprocess.run([sys.executable, str(script), mode], capture_output=True,
                                  text=True, timeout=120) for mode in ("loud", "quiet"))
    warning = "os.fork() was called"
    assert warning in loud.stderr
    after_subprocess, after_fork = quiet.stderr.split("MARK-SUBPROCESS")[1].split("MARK-FORK")
    assert warning not in after_subprocess and warning in after_fork


# --- the web viewer -------------------------------------------------------------------------

def test_view_refuses_a_taken_port_and_picks_free_ones_by_default(workspace, monkeypatch):
    from nnfbctl.commands import viewer

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = nnfb("view", "--web", "--port", str(port), str(workspace["run"]),
                      cwd=workspace["cwd"])
        assert result.returncode == 2
        assert f"--port: port {port} on 127.0.0.1 is in use" in result.stderr
        assert result.stdout == ""
        monkeypatch.setattr(viewer, "DEFAULT_PORT", port)
        web, grpc = viewer.web_ports()
        assert port not in (web, grpc) and web != grpc
        assert viewer.port_free(web) and viewer.port_free(grpc)


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


def _viewer_loaded(driver, grpc_port, received):
    """Sum the bytes the page received from the recording server (the browser's network log)."""
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        params = message.get("params", {})
        if message["method"] == "Network.requestWillBeSent":
            if params["request"]["url"].startswith(f"http://127.0.0.1:{grpc_port}/"):
                received.setdefault(params["requestId"], 0)
        elif message["method"] == "Network.dataReceived" and params["requestId"] in received:
            received[params["requestId"]] += params["dataLength"]
    return sum(received.values())


@pytest.mark.full("a browser (Debian's Chromium, about 25 s): test_view_serves_web_viewer_on_"
                  "loopback_only checks that the viewer serves the recording on 127.0.0.1")
def test_web_viewer_fetches_and_draws_the_recording_in_chromium(workspace, tmp_path):
    """``nnfb view --web`` serves one URL; headless Chromium opens it, fetches the recording
    from the served port and draws a canvas that is not blank."""
    browser, driver_exe = _chromium(), shutil.which("chromedriver")
    if browser is None or driver_exe is None:
        pytest.skip("no Chromium and chromedriver (make install-browser installs them)")
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium (the dev extra)")
    from io import BytesIO

    from PIL import Image
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By

    env = viewer_env(tmp_path)
    proc = subprocess.Popen([str(NNFB), "view", "--web", str(workspace["run"])],
                            cwd=workspace["cwd"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    driver = None
    try:
        first = proc.stdout.readline()
        urls = re.findall(r"http://\S+", first)
        assert len(urls) == 1, first
        grpc_port = int(re.search(r"rerun%2Bhttp://127\.0\.0\.1:(\d+)/proxy", urls[0]).group(1))
        options = webdriver.ChromeOptions()
        options.binary_location = browser
        for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                    "--window-size=1280,800", "--use-angle=swiftshader",
                    "--enable-unsafe-swiftshader", "--disable-background-networking",
                    "--no-first-run", "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"):
            options.add_argument(arg)  # the last: no address but this machine's is looked up
        options.set_capability("goog:loggingPrefs", {"performance": "ALL"})
        driver = webdriver.Chrome(service=Service(driver_exe), options=options)
        driver.get(urls[0])
        received, loaded, blank, deadline = {}, 0, True, time.time() + 240
        while time.time() < deadline:
            time.sleep(2)
            loaded = _viewer_loaded(driver, grpc_port, received)
            canvases = driver.find_elements(By.TAG_NAME, "canvas")
            if loaded and canvases:
                shot = Image.open(BytesIO(canvases[0].screenshot_as_png)).convert("RGB")
                blank = all(low == high for low, high in shot.getextrema())  # one colour
                if not blank:
                    break
        assert loaded > 0, "the viewer fetched nothing from the recording server"
        assert not blank, "the viewer's canvas is blank"
    finally:
        if driver is not None:
            driver.quit()
        proc.terminate()
        _, err = proc.communicate(timeout=30)
    assert "http://" not in err and "\x1b[" not in first + err, err
