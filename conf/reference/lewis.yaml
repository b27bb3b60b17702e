# qd = (sin t, cos t) (000, 002 simulations)
_target_: nnfbctl.references.sinusoid.Sinusoid.create
amplitude: [1.0, 1.0]
frequency: [1.0, 1.0]
phase: [0.0, 1.5707963267948966]
offset: [0.0, 0.0]
