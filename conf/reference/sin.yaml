# qd = (sin t, sin t) (004 exercises)
_target_: nnfbctl.references.sinusoid.Sinusoid.create
amplitude: [1.0, 1.0]
frequency: [1.0, 1.0]
phase: [0.0, 0.0]
offset: [0.0, 0.0]
