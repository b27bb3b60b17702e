# Linear second-order SISO plant yddot + a1 ydot + a2 y = u, actual (3, 5) (000 Example 1)
_target_: nnfbctl.plants.linear2.Linear2.create
a1: 3.0
a2: 5.0
y0: 0.0
ydot0: 0.0
