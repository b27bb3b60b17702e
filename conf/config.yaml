# nnfb: one closed-loop experiment. Groups: plant, controller, reference, gains, sim, record,
# experiment (a file of experiments/, applied last).
defaults:
  - plant: twolink
  - controller: nn
  - reference: lewis
  - gains: lewis
  - sim: rk4
  - record: default
  - _self_
  - experiment: null

hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  job_logging:
    formatters:
      simple:
        format: "%(message)s"
    root:
      level: INFO
