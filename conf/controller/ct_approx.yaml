# Approximate computed torque with estimated masses (004)
_target_: nnfbctl.controllers.classical.computed_torque.ComputedTorque.approximate
m1_hat: 0.85
m2_hat: 2.2
