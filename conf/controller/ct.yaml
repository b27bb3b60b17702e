# Computed torque with the true model, tau = M (qd'' + Kv e' + Kp e) + Vm qdot + G + F
_target_: nnfbctl.controllers.classical.computed_torque.ComputedTorque.exact
