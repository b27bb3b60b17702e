# qd = (0.1 cos(pi t), 0.1 sin(pi t)) (003 Fig. 5)
_target_: nnfbctl.references.sinusoid.Sinusoid.create
amplitude: [0.1, 0.1]
frequency: [3.141592653589793, 3.141592653589793]
phase: [1.5707963267948966, 0.0]
offset: [0.0, 0.0]
