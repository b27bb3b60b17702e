# Constant set-point qd = value (no excitation)
_target_: nnfbctl.references.setpoint.SetPoint.create
value: [0.5, -0.5]
