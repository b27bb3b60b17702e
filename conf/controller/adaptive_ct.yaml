# Craig's adaptive computed torque with estimates kept in a box (004)
_target_: nnfbctl.controllers.adaptive.adaptive_ct.AdaptiveComputedTorque.create
Gamma: 10.0
theta0: [0.5, 1.5]           # m_hat(0), inside [lower, upper]
lower: 0.1
upper: 10.0
Q: null                      # Lyapunov Q; default diag(Kp/2, Kv - I/2) as in 004
estimate_friction: false
