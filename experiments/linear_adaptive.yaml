# @package _global_
# 000 Example 1: yddot + 3 ydot + 5 y = u with the LIP adaptive controller
# v = W_hat^T phi(x) + Kv r, W_hat' = F phi r^T, phi = [ydot, y], W_hat(0) = 0, yd = sin t
# (persistently exciting for two parameters): r -> 0 and W_hat -> (3, 5).
defaults:
  - override /plant: linear2
  - override /controller: adaptive_lip
  - override /reference: sin
controller:
  Gamma: 50.0
  theta0: [0.0, 0.0]
sim:
  t_final: 20.0
