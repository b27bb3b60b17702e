# Adaptive plus robust: the LIP adaptive law and the boundary-layer term (000)
_target_: nnfbctl.controllers.robust.adaptive_robust.AdaptiveRobust.create
Gamma: 10.0
theta0: 0.0
estimate_friction: false
bound: [0.5, 0.0, 0.0]
bound_zeta: 0.0
eps: 0.05
