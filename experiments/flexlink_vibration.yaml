# @package _global_
# Flexible link: nn_singular_perturbation damps the vibration that nn leaves (000 Tikhonov design).
# The De Luca & Siciliano arm with two modes and no structural damping, qd = sin t from rest, 10 s:
# the composite controller (slow NN + fast LQR feedback on the modes) against the rigid-only
# design (nn, the same slow NN: F = 5, G = 1). Claim (nnfbctl/evidence/claims/foundation.py): the mode
# deflection energy integrated over the run and the tip deflection's RMS over the final 5 s are
# at least 3x smaller with the fast feedback, and the rigid angle's RMS error over the final 5 s
# is within 1.5x of the rigid design's. Runs both as a sweep (nnfb summary compares them).
defaults:
  - override /plant: flexlink
controller:
  F: 5.0
  G: 1.0
sim:
  t_final: 10.0
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      controller: nn,nn_singular_perturbation
