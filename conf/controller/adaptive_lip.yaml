# Adaptive control, linear in the parameters: v = W_hat^T phi(x) + Kv r, W_hat' = F phi r^T (000)
_target_: nnfbctl.controllers.adaptive.adaptive_lip.AdaptiveLIP.create
Gamma: 10.0                  # F of 000: scalar, per-parameter list or matrix
theta0: 0.0                  # initial estimates
estimate_friction: false
