"""Small dense products written as broadcast-and-sum.

On the CPU, XLA emits each ``dot`` as a separate library call, which for the 2 x 2 and 11 x 10
operands of the closed loop costs more than the arithmetic; the elementwise form fuses with its
neighbours into one loop. Use these in the right-hand side; ``@`` everywhere else.
"""

import jax.numpy as jnp


def mv(A, x):
    """``A @ x``."""
    return jnp.sum(A * x[None, :], axis=1)


def tmv(A, x):
    """``A.T @ x``."""
    return jnp.sum(A * x[:, None], axis=0)
