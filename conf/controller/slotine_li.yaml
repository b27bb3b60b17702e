# Slotine-Li inertia-related adaptive controller, tau = Y phi_hat + Kv r, phi_hat' = Gamma Y^T r (004)
_target_: nnfbctl.controllers.adaptive.adaptive_lip.AdaptiveLIP.create
Gamma: 10.0
theta0: 0.0                  # m_hat(0) (and friction estimates)
estimate_friction: false     # add viscous and Coulomb columns to the regressor
