plant:
  _target_: nnfbctl.plants.linear.LinearPlant.create
  A:
  - - 1.0050041680558035
    - 0.10016675001984403
  - - 0.10016675001984403
    - 1.0050041680558035
  B:
  - - 0.0050041680558036
  - - 0.10016675001984403
  C: null
  D: null
  x0:
  - 1.0
  - 0.0
  u_max: null
  discrete: true
  sample_time: 0.1
method:
  _target_: nnfbctl.design.methods.howard.Howard.create
  Q: 1.0
  R: 1.0
  K0:
  - - 2
    - 2
  tol: 1.0e-10
  max_iterations: 50
