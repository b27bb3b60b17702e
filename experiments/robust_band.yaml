# @package _global_
# Boundary-layer robust controller on the two-link arm with a nominal model of wrong masses
# (0.85, 2.2) and the bound F = 5 >= ||f - f_hat||: the error does not go to zero but stays in a
# band of size about eps (000 Fig. 3.4.6 "typical behavior of robust controller").
defaults:
  - override /controller: robust
  - override /reference: sin
controller:
  nominal: {m1: 0.85, m2: 2.2}
  bound: [5.0, 0.0, 0.0]
  eps: 0.05
sim:
  t_final: 10.0
