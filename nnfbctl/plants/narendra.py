"""A discrete-time nonlinear plant ``x_{k+1} = f(x_k) + g(x_k) u_k`` (001 "NN control for
discrete time systems"; CATALOG 1.11): the second-order plant of Narendra and Parthasarathy
(1990, IEEE Trans. Neural Networks 1(1), 4-27, Example 2), which the discrete-time NN
controllers of the sources are usually shown on (001 gives the form, not an example)::

    y_{k+1} = y_k y_{k-1} (y_k + c) / (1 + y_k^2 + y_{k-1}^2) + u_k        (c = 2.5)

in state form ``x_k = (y_k, y_{k-1})``, ``g(x) = (1, 0)``. It is tracked: ``q = y_k`` is the
output a reference's ``qd`` is compared with (``e = qd - q``), and ``q_prev = y_{k-1}`` is
measured too, so a discrete-time law reading ``q`` and ``q_prev`` runs on it (its state
updated by :meth:`~nnfbctl.kernel.protocols.Controller.discrete_update` once per step, ``sim=map``):
``controller=nn_discrete_dt``, 002 Table 3 in discrete time.
Unforced, its equilibria are ``y = 0, 0.5, 2`` (for c = 2.5).
"""

import jax.numpy as jnp

from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.state_space import StateSpacePlant, state_vector
from nnfbctl.plants.world import World


@component
class NarendraPlant(StateSpacePlant):
    c: jnp.ndarray
    x0: jnp.ndarray
    world: World

    outputs = ("q", "q_prev")
    position_output = "q"
    discrete_time = True

    @factory("plant")
    @classmethod
    def create(cls, c: float = 2.5, y0: float = 0.0, y_prev0: float = 0.0):
        return cls(jnp.asarray(c, float), state_vector("y0", [y0, y_prev0], 2), World.ideal(1))

    @property
    def n_inputs(self):
        return 1

    @property
    def state_names(self):
        return ("y", "y_prev")

    def output_parts(self, x):
        return {"q": x[:1], "q_prev": x[1:]}

    def phase_planes(self):
        return (("q_prev_1", "q_1"),)  # the return map y_k against y_{k-1}

    def f(self, x):
        y, y_prev = x[0], x[1]
        return y * y_prev * (y + self.c) / (1 + y**2 + y_prev**2)

    def rate(self, t, x, u):
        return jnp.stack([self.f(x) + u[0], x[0]])
