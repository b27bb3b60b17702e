# @package _global_
# Approximate computed torque with wrong masses m1_hat = 0.85, m2_hat = 2.2 (true 0.8, 2.3),
# Kp = 100, Kv = 20, qd = sin t: the tracking errors stay bounded but do not converge to zero
# (004 "approximate computed torque").
defaults:
  - override /controller: ct_approx
  - override /reference: sin
controller:
  m1_hat: 0.85
  m2_hat: 2.2
gains:
  Kp: 100.0
  Kv: 20.0
sim:
  t_final: 20.0
