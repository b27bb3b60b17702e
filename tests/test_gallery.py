"""``make figures`` draws the committed figures: ``python -m nnfbctl.evidence.gallery`` run as
``make figures`` runs it (XLA's default optimization, not the suite's level 0: the LQ designs'
distances near round-off are drawn on a log axis) into a temporary folder matches every file
of ``docs/figures/`` (matplotlib's image comparison)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

FIGURES = Path(__file__).resolve().parent.parent / "docs" / "figures"


@pytest.mark.full("every claim's runs drawn (about a minute); make test evaluates every claim "
                  "on the same runs (test_claims.py) and draws a figure of each kind "
                  "(test_results.py)")
def test_make_figures_draws_the_committed_figures(tmp_path):
    from matplotlib.testing.compare import compare_images

    env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    done = subprocess.run([sys.executable, "-m", "nnfbctl.evidence.gallery", str(tmp_path)],
                          env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    drawn = sorted(p.name for p in tmp_path.glob("*.png"))
    assert drawn == sorted(p.name for p in FIGURES.glob("*.png")), "make figures, then commit"
    differing = [name for name in drawn
                 if compare_images(str(FIGURES / name), str(tmp_path / name), tol=0.5)]
    assert not differing, f"docs/figures/ differs from what make figures draws: {differing}"
