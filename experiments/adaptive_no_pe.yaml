# @package _global_
# Slotine-Li on a set-point with the arm upright (qd = (pi/2, 0), where gravity's regressor
# vanishes): the error converges but the reference is not persistently exciting, the PE level
# falls to zero and the mass estimates stop short of the truth (004 "persistency of excitation:
# reference matters!"; 000 PE condition).
defaults:
  - override /controller: slotine_li
  - override /reference: setpoint
controller:
  Gamma: 10.0
  theta0: [0.0, 0.0]
reference:
  value: [1.5707963267948966, 0.0]
plant:
  q0: [1.2, 0.3]
sim:
  t_final: 20.0
