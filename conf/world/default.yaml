# The world around any plant: a disturbance on its input, a payload change, its sensors
_target_: nnfbctl.plants.world.World.create
disturbance: none            # none | sine | noise (uniform, held over disturbance_period)
disturbance_amplitude: 0.0   # scalar or one per plant input
disturbance_frequency: 1.0   # rad/s, for sine
disturbance_period: 0.01     # s, for noise
payload_mass: 0.0            # added to the plant's payload parameter (an arm's m2) at payload_time
payload_time: 0.0
noise: {q: 0.0, qdot: 0.0}    # sensor noise standard deviation per output (add others with +world.noise.NAME=)
noise_period: 0.001          # s, the noise is held over this period
measured: null               # the outputs the controller sees (null: all of the plant's)
seed: ${sim.seed}
