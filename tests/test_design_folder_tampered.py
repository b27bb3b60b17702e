"""A design folder is data people share: ``controller=designed`` refuses a tampered or corrupt
``design.json`` in one line naming the file and the field (shapes against the plant, finite
values, the law's fields), before anything runs. In-process: the process is not the point."""

import json
import shutil

import pytest
from conftest import nnfb_here


@pytest.fixture(scope="module")
def design(tmp_path_factory):
    root = tmp_path_factory.mktemp("design")
    result = nnfb_here("design", "hydra.run.dir=good", cwd=root)  # kleinman on linear
    assert result.returncode == 0, result.stderr
    return root / "good"


def tampered(design, tmp_path, change):
    folder = tmp_path / "bad"
    shutil.copytree(design, folder)
    document = json.loads((design / "design.json").read_text())
    raw = change(document)  # bytes: the file's whole text; else the document was changed
    (folder / "design.json").write_bytes(raw if isinstance(raw, bytes) else
                                         json.dumps(document).encode())
    return folder


def set_controller(key, value):
    return lambda d: d["controller"].__setitem__(key, value)


CASES = [
    (set_controller("K", [[1.0], [2.0]]), "controller.K: has shape (2, 1); the plant needs (1, 2)"),
    (set_controller("K", [[1.0] * 2_000_000]), "controller.K: has shape (1, 2000000)"),
    (set_controller("K", [["x", 1.0]]), "controller.K: must be numbers"),
    (lambda d: d["controller"].__setitem__("K", [[float("nan"), 1.0]]),
     "controller.K: must be finite"),
    (set_controller("K", [[1e308, 1.0]]), "controller.K: has a value of magnitude 1e+308"),
    (set_controller("P", [[1.0]]), "controller.P: has shape (1, 1); the plant needs (2, 2)"),
    (lambda d: d["controller"].pop("law"), "controller.law: None is not a law nnfb designs"),
    (set_controller("law", "os.system"), "controller.law: 'os.system' is not a law"),
    (lambda d: d["controller"].pop("P"), "controller.P: missing field of the state_feedback"),
    (set_controller("extra", 1), "controller.extra: unknown field of the state_feedback"),
    (lambda d: d.pop("config"), "config.plant and plant: missing"),
    (lambda d: d.pop("plant"), "config.plant and plant: missing"),
    (lambda d: b"[1, 2]", "unreadable: a JSON list, not an object"),
    (lambda d: b"", "unreadable: empty"),
    (lambda d: b'{"controller": ', "unreadable: not JSON"),
]


@pytest.mark.parametrize("change, message", CASES)
def test_a_tampered_design_is_refused_naming_the_file_and_field(design, tmp_path, change,
                                                                message):
    folder = tampered(design, tmp_path, change)
    result = nnfb_here("run", "plant=linear", "controller=designed",
                       f"controller.design={folder}", "sim.t_final=0.1", cwd=tmp_path)
    assert result.returncode == 2, result.stdout + result.stderr
    line = result.stderr.strip()
    assert line.startswith("nnfb: error: ") and "bad/design.json" in line, line
    assert message in line, line
    assert not (tmp_path / "outputs").exists()


def test_the_untampered_design_runs(design, tmp_path):
    result = nnfb_here("run", "plant=linear", "controller=designed",
                       f"controller.design={design}", "sim.t_final=0.1",
                       "record.sinks=[metrics]", "hydra.run.dir=ok", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert json.loads((tmp_path / "ok" / "metrics.json").read_text())["status"] == "ok"
