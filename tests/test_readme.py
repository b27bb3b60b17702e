"""The README's console examples are what the commands print: each block of ``$ nnfb ...``
lines with their output is run in a fresh folder, in order, and compared line by line after
masking what changes from run to run (folder dates, seconds of compiling and simulating,
column padding); ``...`` in a block stands for any lines, a command shown without output is
only run (exit 0), and a dated folder the README names is the one the block's earlier command
printed. A number that goes stale fails here.
"""

import re
import shlex
from pathlib import Path

import pytest
from conftest import nnfb

README = Path(__file__).resolve().parent.parent / "README.md"

# the blocks checked, each named by its first command; the slow ones in the full tier
CHECKED = {
    "make run": (),
    "nnfb run plant.m1=inf": (),
    "nnfb ls": ("nnfb run", "nnfb run -m controller=pd,nn sim.t_final=20"),  # what ls lists
    "nnfb design method=kleinman plant=linear": (),
    "nnfb analyze plant=linear 'plant.A=[[0,1],[-1,-0.5]]' 'plant.C=[[1,0]]'": (),
    "nnfb run experiment=modeling_error_vs_adaptive": (),
    "nnfb list controller": (),
}
SLOW = {
    "nnfb run experiment=nn_family hydra.sweep.dir=multirun/nn_family record.sinks=[metrics]":
        "ten 20-s members, each compiling its own controller; make test sweeps the family's "
        "members with settings of their own (test_nn_family.py)",
    "nnfb tune controller=pd gains.Kv=5 sim.t_final=4 record.final_window=2 --params "
    "gains.Kv,gains.Lam --steps 8 --lr 0.3":
        "eight gradients through a 4-s run; make test tunes in test_sweeps.py and test_cli.py",
}
MASKS = [
    (re.compile(r"\d{4}-\d{2}-\d{2}/\d{2}-\d{2}-\d{2}-\d+"), "DATE/TIME"),
    (re.compile(r"compile [\d.]+ s, simulate [\d.]+ s"), "compile X s, simulate X s"),
    (re.compile(r"after [\d.]+ s"), "after X s"),
    (re.compile(r"\(([\d.]+(e-\d+)?) s\)"), "(X s)"),
    (re.compile(r" +"), " "),
]


def blocks():
    """``{first command: [(command, expected lines)]}`` of the README's console blocks."""
    found = {}
    for block in re.findall(r"```\n(.*?)```", README.read_text(), re.S):
        lines = block.rstrip("\n").split("\n")
        if not lines[0].startswith("$ "):
            continue
        steps = []
        for line in lines:
            if line.startswith("$ "):
                steps.append((line[2:].split("  #")[0].strip(), []))
            else:
                steps[-1][1].append(line)
        found[steps[0][0]] = steps
    return found


BLOCKS = blocks()


def masked(line):
    for pattern, replacement in MASKS:
        line = pattern.sub(replacement, line)
    return line.strip()


def matches(expected, actual):
    """``expected`` lines (``...`` for any lines) against ``actual``, both masked."""
    expected, actual = [masked(x) for x in expected], [masked(x) for x in actual]
    position = 0
    for i, line in enumerate(expected):
        if line == "...":
            following = expected[i + 1] if i + 1 < len(expected) else None
            while position < len(actual) and actual[position] != following:
                position += 1
            continue
        if position >= len(actual) or actual[position] != line:
            return False, line, actual[position] if position < len(actual) else "<end>"
        position += 1
    return position == len(actual), "<end>", actual[position:] or "<end>"


DATED = re.compile(r"\b(?:outputs|multirun|designs)/\d{4}-\d{2}-\d{2}/\d{2}-\d{2}-\d{2}-\d+")


def folders_named(expected, actual):
    """``{README's dated folder: the one printed}`` from lines that match when masked."""
    named = {}
    for want in expected:
        if DATED.search(want):
            got = next((line for line in actual if masked(line) == masked(want)), "")
            named.update(zip(DATED.findall(want), DATED.findall(got)))
    return named


def run_line(command, cwd):
    words = shlex.split(command)
    if words == ["make", "run"]:
        return [".venv/bin/nnfb run"], nnfb("run", cwd=cwd)
    assert words[0] == "nnfb", command
    return [], nnfb(*words[1:], cwd=cwd)


def check_block(first, tmp_path):
    for command in CHECKED.get(first, ()):
        assert run_line(command, tmp_path)[1].returncode == 0, command
    named = {}
    for command, expected in BLOCKS[first]:
        for readme_folder, folder in named.items():
            command = command.replace(readme_folder, folder)
        echoed, result = run_line(command, tmp_path)
        if not expected:
            assert result.returncode == 0, (command, result.stderr)
            continue
        actual = echoed + (result.stdout + result.stderr).rstrip("\n").split("\n")
        actual = [line for line in actual if line and not line.startswith("[20")]  # Hydra's log
        ok, wanted, got = matches(expected, actual)
        assert ok, f"README: `{command}` prints {got!r} where the README shows {wanted!r}"
        named.update(folders_named(expected, actual))


@pytest.mark.parametrize("first", [*CHECKED, *(pytest.param(name, marks=pytest.mark.full(
    reason)) for name, reason in SLOW.items())])
def test_a_readme_example_prints_what_the_readme_shows(first, tmp_path):
    assert first in BLOCKS, f"the README has no console block starting with `$ {first}`"
    check_block(first, tmp_path)


def test_every_console_block_is_checked_or_has_its_reason():
    assert set(BLOCKS) == {*CHECKED, *SLOW}, set(BLOCKS) ^ {*CHECKED, *SLOW}


def test_the_comparison_sees_a_stale_number():
    assert matches(["status: ok RMS e [0.0733]", "..."], ["status: ok  RMS e [0.0733]", "x"])[0]
    assert not matches(["status: ok RMS e [0.0733]"], ["status: ok RMS e [0.0734]"])[0]
    assert not matches(["a", "b"], ["a"])[0] and not matches(["a"], ["a", "b"])[0]
