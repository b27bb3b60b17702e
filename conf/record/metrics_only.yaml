# Only metrics.json (large sweeps)
defaults:
  - /schema/record@_here_
  - _self_
every: 10
final_window: 5.0
sinks: [metrics]
