# Direct reinforcement adaptive learning NN: the net sees only R = sgn(r) (002 eqs. 42-43)
_target_: nnfbctl.controllers.nn.dral.DRAL.create
hidden: 10                   # sigmoid units of the fixed (random, seeded) hidden layer
F: 50.0                      # learning rate, F = F I
kappa: 0.1                   # sigma-modification, W' = F sigma R^T - kappa F W
Kz: 0.1                      # robustifying gain
Zm: 20.0                     # bound on the ideal weights
V_init_scale: 1.0            # fixed hidden layer uniform on [-scale, scale]
input: plain                 # NN input: plain (002 eq. 22) or preprocessed (002 eq. 33)
seed: ${sim.seed}
