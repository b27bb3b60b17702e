# Constant set-point qd = value (no excitation)
_target_: nnfbctl.references.setpoint.SetPoint.create
value: [0.5, -0.5]
step_time: 0.0      # s: qd is `initial` before it, `value` from it on (a step response)
initial: 0.0        # qd before step_time (a number or one per joint)
