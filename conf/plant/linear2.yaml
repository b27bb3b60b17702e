# Linear second-order SISO plant yddot + a1 ydot + a2 y = u, actual (3, 5) (000 Example 1)
_target_: nnfbctl.plants.linear2.Linear2.create
a1: 3.0
a2: 5.0
y0: 0.0
ydot0: 0.0
disturbance: none            # none | sine | noise
disturbance_amplitude: 0.0
disturbance_frequency: 1.0
noise_y: 0.0
noise_ydot: 0.0
seed: ${sim.seed}
