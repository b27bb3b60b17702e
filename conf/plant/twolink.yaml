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
disturbance: none            # none | sine | noise
disturbance_amplitude: [0.0, 0.0]
disturbance_frequency: [1.0, 1.0]
disturbance_period: 0.01
payload_mass: 0.0            # added to m2 at payload_time (004 sudden load change)
payload_time: 0.0
noise_q: 0.0                 # measurement noise standard deviations
noise_qdot: 0.0
noise_period: 0.001
seed: ${sim.seed}
