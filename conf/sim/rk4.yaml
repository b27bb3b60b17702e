# Fixed-step classical Runge-Kutta, dt = 1 ms
defaults:
  - /sim_schema@_here_
  - _self_
integrator: rk4
dt: 0.001
t_final: 10.0
