plant:
  _target_: nnfbctl.plants.linear.LinearPlant.create
  A:
  - - -1.01887
    - 0.90506
    - -0.00215
  - - 0.82225
    - -1.07741
    - -0.17555
  - - 0.0
    - 0.0
    - -1.0
  B:
  - - 0.0
  - - 0.0
  - - 1.0
  C:
  - - 1.0
    - 0.0
    - 0.0
  - - 0.0
    - 1.0
    - 0.0
  D:
  - - 1.0
  - - 0.0
  - - 0.0
  x0:
  - 0.1
  - 0.0
  - 0.0
  u_max: null
  discrete: false
method:
  _target_: nnfbctl.design.methods.opfb_hinf.HinfOutputFeedback.create
  gamma: 5.0
  Q: 1.0
  R: 1.0
  tol: 1.0e-09
  max_iterations: 200
