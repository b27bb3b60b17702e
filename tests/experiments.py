"""Run an experiment file of experiments/ in-process (kept for tests; see
nnfbctl.evidence.claims)."""

from nnfbctl.evidence.claims import compose_experiment, run_experiment_file

__all__ = ["compose_experiment", "run_experiment_file"]
