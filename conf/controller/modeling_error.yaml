# Modeling-error-driven adaptive controller, theta' = gamma H (M e'' + tau_fb) (003)
_target_: nnfbctl.controllers.adaptive.modeling_error.ModelingError.create
gamma: 1.0 
h: 0.0                       # e-modification gain (0: off)
theta0: 0.0
