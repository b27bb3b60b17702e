# Discrete-time linear plant: the inverted pendulum q'' = q + u sampled at 0.1 s, open-loop unstable (001)
_target_: nnfbctl.plants.linear.LinearPlant.create
# A = expm(T Ac), B = int_0^T expm(s Ac) ds Bc with Ac = [[0, 1], [1, 0]], Bc = [0, 1] (zero-order
# hold); eigenvalues of A: exp(0.1) = 1.105 and exp(-0.1) = 0.905. u = -[2, 2] x stabilizes it
# (spectral radius 0.905): the K0 of method=howard or qlearning, method.K0=[[2,2]]
A: [[1.0050041680558035, 0.10016675001984403], [0.10016675001984403, 1.0050041680558035]]
B: [[0.0050041680558036], [0.10016675001984403]]
C: null          # the measured output y = C x (null: C = I)
D: null          # disturbance input matrix; null: none
x0: [1.0, 0.0]
u_max: null      # |u_i| <= u_max when given
discrete: true
sample_time: 0.1   # seconds per step: A, B are the zero-order-hold discretization above
