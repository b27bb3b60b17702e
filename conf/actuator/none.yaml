# Ideal actuator: the plant receives the command as it is
_target_: nnfbctl.actuators.ideal.Ideal.create
