"""The friction experiment from the command line (its claim:
``nnfbctl/evidence/claims/foundation.py``, ``nn_friction``)."""

import json

from conftest import nnfb


def test_experiment_runs_from_the_command_line_as_a_sweep_of_both(tmp_path):
    result = nnfb("run", "experiment=nn_friction", "sim.t_final=0.5", "record.final_window=0.2",
                  "record.sinks=[metrics]", "hydra.sweep.dir=sweep", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    metrics = [json.loads((tmp_path / "sweep" / str(i) / "metrics.json").read_text())
               for i in range(2)]
    assert [m["choices"]["controller"] for m in metrics] == ["nn", "pd"]
    assert all(m["status"] == "ok" for m in metrics)
