"""Jun Wang's transiently chaotic neural network, one neuron (001 "Chaos in dynamic neural
networks" and its MATLAB file ``tcnn``; CATALOG 1.11), as a discrete-time plant::

    x_k     = 1 / (1 + exp(-y_k / eps))                  (the neuron's output)
    y_{k+1} = a y_k + g - z_k (x_k - I0) + u_k
    z_{k+1} = (1 - b) z_k                                (the self-feedback, decaying)

with 001's constants a = 0.9, eps = 1/250 (the MATLAB file's ``e``), I0 = 0.65, g = 1e-4,
b = 1e-3, z_1 = 0.08. The MATLAB file starts from ``y(1) = rand``; here ``y0`` is a config
value (0.283 by default). The state is ``(y, z)``; both are outputs, ``x`` is logged beside
them. While ``z`` is large the map is chaotic; as it decays the neuron settles on a fixed
point (the transient chaos of Chen and Aihara's model, which Wang's follows).

``stretching = ln |dy_{k+1}/dy_k| = ln |a - z_k x_k (1 - x_k) / eps|`` is logged at every
step: the map's Jacobian in ``(y, z)`` is upper triangular with the constant ``1 - b`` below,
so its largest Lyapunov exponent over a stretch of steps is the larger of the mean of
``stretching`` there and ``ln(1 - b) < 0``.
"""

import jax
import jax.numpy as jnp

from nnfbctl.kernel.errors import ConfigError, require_nonnegative, require_positive, show
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.state_space import StateSpacePlant
from nnfbctl.plants.world import World


@component
class TransientlyChaoticNN(StateSpacePlant):
    a: jnp.ndarray
    eps: jnp.ndarray
    I0: jnp.ndarray
    g: jnp.ndarray
    b: jnp.ndarray
    x0: jnp.ndarray
    world: World

    outputs = ("y", "z")
    discrete_time = True

    @factory("plant")
    @classmethod
    def create(cls, a: float = 0.9, eps: float = 1 / 250, I0: float = 0.65, g: float = 1e-4,
               b: float = 1e-3, z0: float = 0.08, y0: float = 0.283):
        require_nonnegative("a", a)
        require_positive("eps", eps)
        if not 0 < b < 1:
            raise ConfigError("b", f"must be in (0, 1) (z decays without changing sign), "
                              f"got {show(b)}")
        require_nonnegative("z0", z0)
        values = (a, eps, I0, g, b)
        return cls(*(jnp.asarray(v, float) for v in values), jnp.asarray([y0, z0], float),
                   World.ideal(1))

    @property
    def n_inputs(self):
        return 1

    @property
    def state_names(self):
        return ("y", "z")

    def output_parts(self, state):
        return {"y": state[:1], "z": state[1:]}

    def phase_planes(self):
        return (("z_1", "y_1"),)  # the chaotic band of y narrowing as z decays

    def neuron_output(self, y):
        return jax.nn.sigmoid(y / self.eps)

    def rate(self, t, state, u):
        y, z = state[0], state[1]
        x = self.neuron_output(y)
        return jnp.stack([self.a * y + self.g - z * (x - self.I0) + u[0], (1 - self.b) * z])

    def invariants(self, state):
        y, z = state[0], state[1]
        x = self.neuron_output(y)
        slope = self.a - z * x * (1 - x) / self.eps
        return {"x": x, "stretching": jnp.log(jnp.abs(slope))}
