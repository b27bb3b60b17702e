# Saturation: each input limited to [-u_max, u_max] (a drive's torque limit)
_target_: nnfbctl.actuators.saturation.Saturation.create
u_max: 50.0
