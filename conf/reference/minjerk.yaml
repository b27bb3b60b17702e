# Minimum-jerk point-to-point move from start to goal
_target_: nnfbctl.references.minimum_jerk.MinimumJerk.create
start: [0.0, 0.0]
goal: [1.0, -0.5]
t_start: 0.5
duration: 2.0
