# Only metrics.json (large sweeps)
defaults:
  - /record_schema@_here_
  - _self_
every: 10
final_window: 5.0
sinks: [metrics]
