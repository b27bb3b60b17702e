"""What every rigid mechanical model shares: ``M(q) qddot + Vm(q, qdot) qdot + G(q) + F(qdot) = tau``."""

import jax.numpy as jnp

from nnfbctl.linalg import mv


def solve_inertia(M, b):
    """``M^{-1} b`` for the symmetric positive definite inertia matrix (closed form for 2 x 2)."""
    if M.shape == (2, 2):
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        return jnp.stack([M[1, 1] * b[0] - M[0, 1] * b[1], M[0, 0] * b[1] - M[1, 0] * b[0]]) / det
    return jnp.linalg.solve(M, b)


class RigidBodyModel:
    """Mixin for a model offering ``M``, ``Vm``, ``G``, ``F``; gives the terms built from them."""

    def forward_dynamics(self, q, qdot, tau):
        """``qddot = M^{-1} (tau - Vm qdot - G - F)``."""
        rhs = tau - mv(self.Vm(q, qdot), qdot) - self.G(q) - self.F(qdot)
        return solve_inertia(self.M(q), rhs)

    def inverse_dynamics(self, q, qdot, qddot):
        """``tau = M qddot + Vm qdot + G + F``."""
        return mv(self.M(q), qddot) + mv(self.Vm(q, qdot), qdot) + self.G(q) + self.F(qdot)

    def kinetic_energy(self, q, qdot):
        return 0.5 * qdot @ self.M(q) @ qdot
