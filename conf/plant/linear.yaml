# Linear plant x' = A x + B u + D d, y = C x (discrete: true for x(k+1) = A x(k) + B u(k)) (001)
_target_: nnfbctl.plants.linear.LinearPlant.create
A: [[0.0, 1.0], [-1.0, -0.5]]
B: [[0.0], [1.0]]
C: null          # the measured output y = C x (null: C = I)
D: null          # disturbance input matrix (001's H-infinity problem); null: none
x0: [1.0, 0.0]
u_max: null      # |u_i| <= u_max when given
discrete: false
sample_time: null  # discrete: the seconds one step stands for (null: not given)
