# @package _global_
# 000 "Example. Linear System": actual yddot + 3 ydot + 5 y = u, assumed (4, 2), so
# |f - f_hat| = |-ydot + 3 y| <= sqrt(10) ||x||; the robust controller with F(x) = 3.2 ||x|| keeps r
# in a band of size about eps instead of driving it to zero.
defaults:
  - override /plant: linear2
  - override /controller: robust
  - override /reference: sin
controller:
  nominal: {a1: 4.0, a2: 2.0}
  bound: [0.0, 3.2, 0.0]
  eps: 0.05
sim:
  t_final: 10.0
