# @package _global_
# Gain tuning with Optuna (hydra-optuna-sweeper): PD on the two-link arm, minimize the RMS error
# over the final window with Kv in [5, 50] and Lam in [1, 20]; each batch of n_jobs trials is one
# vmapped simulation. Run with nnfb run experiment=tune_pd_optuna (more trials:
# hydra.sweeper.n_trials=100); the best values are in optimization_results.yaml of the sweep.
defaults:
  - override /controller: pd
  - override /hydra/sweeper: optuna
objective: rms_e_final
record:
  sinks: [metrics]
hydra:
  mode: MULTIRUN
  sweeper:
    direction: minimize
    n_trials: 12
    n_jobs: 4
    sampler:
      seed: 0
    params:
      gains.Kv: interval(5, 50)
      gains.Lam: interval(1, 20)
