# @package _global_
# Craig's adaptive computed torque on the two-link arm, qd = sin t, Kp = 100, Kv = 20, P from the
# Lyapunov equation with 004's Q, estimates kept in [0.1, 10] kg: the tracking error converges
# while the estimates stay in their box (004 "adaptive CT controller", Craig 1985).
defaults:
  - override /controller: adaptive_ct
  - override /reference: sin
controller:
  Gamma: 50.0
  theta0: [0.5, 1.5]
  lower: 0.1
  upper: 10.0
gains:
  Kp: 100.0
  Kv: 20.0
sim:
  t_final: 30.0
