# Boundary-layer robust controller, tau = f_hat + Kv r - v_r (000)
_target_: nnfbctl.controllers.robust.robust.Robust.create
nominal: null                # assumed parameters, e.g. {a1: 4, a2: 2}; null: the true model
bound: [0.0, 3.2, 0.0]       # F(x) = rho0 + rho1 ||x|| + rho2 ||x||^2 (+ bound_zeta ||zeta1||)
bound_zeta: 0.0
eps: 0.05                    # boundary layer
