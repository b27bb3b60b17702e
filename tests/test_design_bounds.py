"""Design methods are size-checked before they start: a tolerance below float64's round-off, an
iteration count, a number of steps or samples, or a basis that would exhaust the machine is
refused with the numbers (issue: memory and time without bounds). In-process."""

import pytest
from conftest import nnfb_here


@pytest.mark.parametrize("overrides, message", [
    (["method=kleinman", "method.tol=1e-300"], "method.tol: must be >= 1e-14, got 1e-300"),
    (["method=hji", "plant=rtac", "method.inner_tol=1e-20"], "method.inner_tol: must be >= 1e-14"),
    (["method=kleinman", "method.max_iterations=100000000"],
     "method.max_iterations: must be an integer from 1 to 100000"),
    (["method=orbit_transfer", "plant=rocket", "method.steps=100000000"],
     "method.steps: must be an integer from 10 to 1000000"),
    (["method=hdp", "plant=linear_discrete", "method.samples=100000000"],
     "method.samples: must be an integer from 1 to 1000000"),
    (["method=hji", "plant=rtac", "method.order=50"],
     "method.order: 50 gives up to 316251 basis functions on 625 mesh points"),
])
def test_a_design_beyond_the_machine_is_refused_before_it_starts(tmp_path, overrides, message):
    result = nnfb_here("design", *overrides, cwd=tmp_path)
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.startswith(f"nnfb: error: {message}"), result.stderr
    assert not (tmp_path / "designs").exists()
