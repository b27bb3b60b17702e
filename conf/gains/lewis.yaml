# Kv = 20, Lam = 5, Kp = 100 (002 simulations; 004 Kp, Kv)
defaults:
  - /gains_schema@_here_
  - _self_
Kv: 20.0
Lam: 5.0
Kp: 100.0
