# nnfb: one closed-loop experiment. Groups: plant, world, controller, reference, gains, sim, record,
# experiment (a file of experiments/, applied last).
defaults:
  - _self_  # first: a component's own file may set the keys below (nn_discrete's sample_period)
  - plant: twolink
  - world: default
  - actuator: none
  - controller: nn
  - reference: lewis
  - gains: lewis
  - sim: rk4
  - record: default
  - experiment: null
  - override hydra/launcher: batched

# metrics.json key returned to a sweeper that optimizes (e.g. rms_e_final with hydra/sweeper=optuna)
objective: null

# every controller can run as a sampled-data controller: computed every sample_period seconds (a
# multiple of sim.dt) and held in between (zero-order hold); sample_delay applies each input one
# sample later (the computation delay of a digital controller); a digital controller's file sets
# its own (nn_discrete: sample_period follows its T)
controller:
  sample_period: null
  sample_delay: false

hydra:
  help:
    app_name: nnfb run
    template: |-
      nnfb run: simulate one closed-loop experiment and write its run folder
      (timeseries.parquet, recording.rrd, metrics.json).

      Usage:  nnfb run [group=option ...] [key=value ...]
              nnfb run -m key=a,b,c ...        (a sweep, one run folder per member)
              nnfb run experiment=NAME         (a reproduced figure or claim, see: nnfb list experiment)
              nnfb run --cfg job               (print the composed config and exit)

      == Configuration groups (nnfb list GROUP describes the options) ==
      $APP_CONFIG_GROUPS

      == Config (override any key: key=value) ==
      $CONFIG
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  callbacks:
    run_folder:
      _target_: nnfbctl.commands.run_folder.RunFolder
    sweep_summary:
      _target_: nnfbctl.commands.sweep.summary.SweepSummary
  hydra_logging:
    loggers:
      alembic:  # imported by the Optuna sweeper; its INFO lines are about database migrations
        level: WARNING
  job_logging:
    formatters:
      simple:
        format: "%(message)s"
    root:
      level: INFO
