# Adaptive Dormand-Prince 8(5,3) (scipy) on the same right-hand side, for accuracy checks
defaults:
  - /sim_schema@_here_
  - _self_
integrator: dop853
dt: 0.001
t_final: 10.0
rtol: 1.0e-10
atol: 1.0e-10
