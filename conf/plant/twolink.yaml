# Two-link planar arm, point masses (CATALOG 1.1; 002, 003, 004)
_target_: nnfbctl.plants.twolink.TwoLinkArm.create
m1: 0.8
m2: 2.3
a1: 1.0
a2: 1.0
g: 9.8
q0: [0.0, 0.0]
qdot0: [0.0, 0.0]
friction_viscous: [0.0, 0.0]
friction_coulomb: [0.0, 0.0]
