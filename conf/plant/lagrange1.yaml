# One-DOF Lagrange plant yddot + d(y, ydot) + k(y) = u, nonlinear damping and stiffness (000 Example 2)
_target_: nnfbctl.plants.lagrange1.Lagrange1.create
c1: 0.5                      # viscous damping
c2: 0.3                      # quadratic damping ydot |ydot|
Fc: 0.8                      # Coulomb friction, smoothed by tanh(ydot / eps_friction)
k1: 2.0                      # linear stiffness
k3: 1.0                      # cubic stiffness
eps_friction: 0.05
y0: 0.0
ydot0: 0.0
