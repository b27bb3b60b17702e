"""Small dense products written as broadcast-and-sum.

On the CPU, XLA emits each ``dot`` as a separate library call, which for the 2 x 2 and 11 x 10
operands of the closed loop costs more than the arithmetic; the elementwise form fuses with its
neighbours into one loop. Use these in the right-hand side; ``@`` everywhere else.
"""

import jax
import jax.numpy as jnp


def mv(A, x):
    """``A @ x``."""
    return jnp.sum(A * x[None, :], axis=1)


def tmv(A, x):
    """``A.T @ x``."""
    return jnp.sum(A * x[:, None], axis=0)


UNROLLED_SOLVE_MAX = 8  # above this size the solve is a loop: its program does not grow with n


def spd_solve(A, b):
    """``A^{-1} b`` for a small symmetric positive definite ``A``: Cholesky and the two
    triangular solves as column operations, which fuse, where a LAPACK call per right-hand side
    evaluation costs several times the arithmetic (6 x 6: 2x faster). Up to
    :data:`UNROLLED_SOLVE_MAX` unknowns the columns are unrolled; above, the same operations in
    the same order run as three loops over the columns, so that the compiled program (and its
    compile time) does not grow with ``n`` (a 50-link arm)."""
    if A.shape[0] <= UNROLLED_SOLVE_MAX:
        return _spd_solve_unrolled(A, b)
    return _spd_solve_rolled(A, b)


def _spd_solve_unrolled(A, b):
    n = A.shape[0]
    rows = jnp.arange(n)
    columns = []  # of the Cholesky factor L, A = L L^T
    for j in range(n):
        column = jnp.where(rows >= j, A[:, j], 0.0) / jnp.sqrt(A[j, j])
        columns.append(column)
        A = A - column[:, None] * column[None, :]
    L = jnp.stack(columns, axis=1)
    y, residual = [], b
    for j in range(n):
        y.append(residual[j] / L[j, j])
        residual = residual - L[:, j] * y[j]
    x, residual = [None] * n, jnp.stack(y)
    for j in reversed(range(n)):
        x[j] = residual[j] / L[j, j]
        residual = residual - L[j, :] * x[j]
    return jnp.stack(x)


def _spd_solve_rolled(A, b):
    n = A.shape[0]
    rows = jnp.arange(n)

    def factor(j, carry):
        A, L = carry
        column = jnp.where(rows >= j, A[:, j], 0.0) / jnp.sqrt(A[j, j])
        return A - column[:, None] * column[None, :], L.at[:, j].set(column)

    _, L = jax.lax.fori_loop(0, n, factor, (A, jnp.zeros_like(A)))

    def forward(j, carry):
        y, residual = carry
        y_j = residual[j] / L[j, j]
        return y.at[j].set(y_j), residual - L[:, j] * y_j

    y, _ = jax.lax.fori_loop(0, n, forward, (jnp.zeros_like(b), b))

    def backward(i, carry):
        x, residual = carry
        j = n - 1 - i
        x_j = residual[j] / L[j, j]
        return x.at[j].set(x_j), residual - L[j, :] * x_j

    x, _ = jax.lax.fori_loop(0, n, backward, (jnp.zeros_like(b), y))
    return x
