# @package _global_
# Slotine-Li on the two-link arm with m_hat(0) = 0, qd = sin t, Kv = 20, Lam = 5, Gamma = 10 I:
# the errors converge and m_hat -> (0.8, 2.3) (000 Fig. 3.4.3; 004 exercise "adaptive controller,
# inertia related").
defaults:
  - override /controller: slotine_li
  - override /reference: sin
controller:
  Gamma: 10.0
  theta0: [0.0, 0.0]
gains:
  Kv: 20.0
  Lam: 5.0
sim:
  t_final: 20.0
