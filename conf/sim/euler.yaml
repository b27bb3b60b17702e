# Fixed-step forward Euler, dt = 0.1 ms
defaults:
  - /sim_schema@_here_
  - _self_
integrator: euler
dt: 0.0001
t_final: 10.0
