# Log every 10 steps; write Parquet, Rerun and metrics
defaults:
  - /record_schema@_here_
  - _self_
every: 10
final_window: 5.0
sinks: [parquet, rerun, metrics]
