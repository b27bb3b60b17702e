"""A run or sweep folder is data people share: every reader gives one line naming the file and
what is wrong for a truncated, empty, garbage or wrong-shaped file, and the listings mark such a
folder ``unreadable`` and go on (issue: corrupt files crash the readers). In-process: the
process is not what is tested."""

import shutil

import pytest
from conftest import nnfb_here

CORRUPT = {
    "timeseries.parquet": {"truncated": lambda b: b[:1000], "empty": lambda b: b"",
                           "garbage": lambda b: b"PAR1 not parquet at all"},
    "metrics.json": {"truncated": lambda b: b[: len(b) // 2], "empty": lambda b: b"",
                     "a list": lambda b: b"[1, 2]",
                     "5000 digits": lambda b: b'{"rms_e": ' + b"9" * 5000 + b"}"},
    ".hydra/overrides.yaml": {"malformed": lambda b: b"- [unclosed\n",
                              "a mapping": lambda b: b"a: 1\n"},
}
CASES = [(name, kind) for name, kinds in CORRUPT.items() for kind in kinds]


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("good")
    result = nnfb_here("run", "hydra.run.dir=outputs/good", "sim.t_final=0.2", cwd=root)
    assert result.returncode == 0, result.stderr
    return root / "outputs" / "good"


def corrupted(good_run, tmp_path, name, kind):
    run = tmp_path / "outputs" / "bad"
    shutil.copytree(good_run, run)
    (run / name).write_bytes(CORRUPT[name][kind]((good_run / name).read_bytes()))
    return run


def one_error_line(result, fragment):
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert len(lines) == 1 and lines[0].startswith("nnfb: error: "), result.stderr
    assert fragment in lines[0] and "unreadable" in lines[0], lines[0]
    assert "Traceback" not in result.stderr + result.stdout


@pytest.mark.parametrize("name, kind", CASES)
def test_every_reader_names_the_corrupt_file(good_run, tmp_path, name, kind):
    run = corrupted(good_run, tmp_path, name, kind)
    readers = [("show", str(run)), ("plot", str(run)), ("plot", str(run), str(good_run)),
               ("animate", str(run))]
    if name == "timeseries.parquet":
        readers = [r for r in readers if r[0] != "show"]  # show reads no series
    for args in readers:
        one_error_line(nnfb_here(*args, cwd=tmp_path), f"bad/{name}")


@pytest.mark.parametrize("name, kind", [c for c in CASES if c[0] != "timeseries.parquet"])
def test_ls_marks_the_folder_unreadable_and_lists_the_others(good_run, tmp_path, name, kind):
    corrupted(good_run, tmp_path, name, kind)
    shutil.copytree(good_run, tmp_path / "outputs" / "fine")
    result = nnfb_here("ls", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = {line.split()[0]: line for line in result.stdout.splitlines()[1:]}
    assert "ok" in rows["outputs/fine"]
    if name == "metrics.json":
        assert "unreadable" in rows["outputs/bad"]


def test_summary_marks_an_unreadable_member_and_keeps_the_others(tmp_path):
    result = nnfb_here("run", "-m", "hydra.sweep.dir=sweep", "gains.Kv=10,20,30",
                       "sim.t_final=0.2", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    (tmp_path / "sweep" / "1" / "metrics.json").write_text("[")
    (tmp_path / "sweep" / "summary.parquet").unlink()
    result = nnfb_here("summary", "sweep", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    statuses = [line.split()[-2] if "unreadable" not in line else "unreadable"
                for line in result.stdout.splitlines() if line[:1].isdigit()]
    assert statuses.count("unreadable") == 1 and len(statuses) == 3, result.stdout
    (tmp_path / "sweep" / "summary.parquet").write_bytes(b"garbage")
    one_error_line(nnfb_here("summary", "sweep", cwd=tmp_path), "sweep/summary.parquet")


def test_reproduce_checks_the_old_folder_before_running(good_run, tmp_path):
    run = corrupted(good_run, tmp_path, "timeseries.parquet", "truncated")
    result = nnfb_here("reproduce", str(run), "-o", "new", cwd=tmp_path)
    one_error_line(result, "bad/timeseries.parquet")
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("args", [("--speed", "1e-9"), ("--fps", "100000")])
def test_an_animation_too_long_to_draw_is_refused_with_the_numbers(good_run, tmp_path, args):
    result = nnfb_here("animate", str(good_run), "-o", str(tmp_path / "a.gif"), *args,
                       cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "frames; at most 6000" in result.stderr and result.stderr.count("\n") == 1
    assert not (tmp_path / "a.gif").exists()


@pytest.mark.parametrize("port", ["-1", "0", "65535", "70000"])
def test_view_refuses_a_port_it_cannot_serve_on(good_run, tmp_path, port):
    result = nnfb_here("view", str(good_run), "--web", "--port", port, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr == (f"nnfb: error: --port: must be from 1024 to 65534 (the recording "
                             f"is served on the next port), got {port}\n")


def test_view_refuses_a_truncated_recording(good_run, tmp_path):
    run = tmp_path / "outputs" / "bad"
    shutil.copytree(good_run, run)
    data = (good_run / "recording.rrd").read_bytes()
    (run / "recording.rrd").write_bytes(data[: len(data) // 2])
    one_error_line(nnfb_here("view", str(run), "--web", cwd=tmp_path), "bad/recording.rrd")
