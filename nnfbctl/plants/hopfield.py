"""Hopfield nets (002 eqs. 16-18; CATALOG 1.11), ``n`` neurons with symmetric weights ``W``,
bias ``bias`` and the activation ``v = sigma(x) = tanh(gain x)``:

* ``plant=hopfield``, continuous (002 eq. 16): ``tau_i x_i' = -x_i + sum_j w_ij sigma(x_j) +
  bias_i + u_i``;
* ``plant=hopfield_discrete`` (002 eq. 18): ``x_i(k+1) = p_i x_i(k) + sum_j w_ij sigma(x_j(k))
  + bias_i + u_i(k)``, run with ``sim=map``.

002 eq. 17 (the output ``y = W sigma(x)``) is logged as ``y``, the neurons' outputs as ``v``.
002 gives no energy function; ``energy`` is Hopfield's (Hopfield 1984, PNAS 81, 3088) in these
variables, with ``G(v) = int_0^v sigma^{-1} = x sigma(x) - ln cosh(gain x) / gain``::

    E = -1/2 v^T W v - bias^T v + sum_i c_i G(v_i)     (c_i = 1; discrete: c_i = 1 - p_i)

Along the continuous net ``E' = -sum_i tau_i sigma'(x_i) x_i'^2 <= 0`` (Hopfield's argument).
For the discrete net with every neuron updated at once the standard argument (Marcus and
Westervelt 1989, Phys. Rev. A 40, 501, for ``p = 0``) extended to ``0 <= p_i < 1`` gives
``E(k+1) - E(k) <= -1/2 dv^T (W + diag(1 + p_i) / gain) dv``: non-increasing when that matrix
is positive semidefinite (the default weights satisfy it: eigenvalues of W are 2 and -1,
``(1 + p) / gain = 1.5``). ``E`` is the energy of the net with its bias; a constant input ``u``
from ``controller=none`` adds ``-u^T v``, which is not in the logged value.
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import ConfigError, numeric_array, require_positive, show
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.state_space import StateSpacePlant, state_vector
from nnfbctl.plants.world import World

DEFAULT_WEIGHTS = ((0.5, 1.5), (1.5, 0.5))


def symmetric_weights(value):
    W = numeric_array("weights", value, allowed="a square matrix (a list of n lists of n)")
    if W.ndim != 2 or W.shape[0] != W.shape[1] or W.shape[0] < 1:
        raise ConfigError("weights", f"must be a square matrix (a list of n lists of n), got "
                          f"{show(value)}")
    if not np.allclose(W, W.T, rtol=0, atol=1e-12):
        raise ConfigError("weights", f"must be symmetric (w_ij = w_ji: the energy function "
                          f"needs it), got {show(value)}")
    return jnp.asarray(W)


def log_cosh(y):
    a = jnp.abs(y)
    return a + jnp.log1p(jnp.exp(-2 * a)) - jnp.log(2.0)


class HopfieldNet(StateSpacePlant):
    """What both nets share: weights, bias, gain and the energy."""

    @classmethod
    def parameters(cls, weights, bias, gain, x0, **per_neuron):
        W = symmetric_weights(weights)
        n = W.shape[0]
        require_positive("gain", gain)
        vectors = {key: state_vector(key, value, n) for key, value in per_neuron.items()}
        return dict(weights=W, bias=state_vector("bias", bias, n), gain=jnp.asarray(gain, float),
                    x0=state_vector("x0", x0, n), world=World.ideal(n), **vectors)

    def activation(self, x):
        return jnp.tanh(self.gain * x)

    def synaptic_input(self, x):
        return self.weights @ self.activation(x) + self.bias

    def energy_weights(self):
        return jnp.ones_like(self.x0)

    def invariants(self, x):
        v = self.activation(x)
        G = x * v - log_cosh(self.gain * x) / self.gain
        energy = (-0.5 * v @ self.weights @ v - self.bias @ v
                  + jnp.sum(self.energy_weights() * G))
        return {"v": v, "y": self.weights @ v, "energy": energy}


@component
class Hopfield(HopfieldNet):
    weights: jnp.ndarray
    bias: jnp.ndarray
    gain: jnp.ndarray
    x0: jnp.ndarray
    world: World
    tau: jnp.ndarray

    @factory("plant")
    @classmethod
    def create(cls, weights=DEFAULT_WEIGHTS, bias=0.0, tau=1.0, gain: float = 1.0,
               x0=(0.3, -0.5)):
        require_positive("tau", tau)
        return cls(**cls.parameters(weights, bias, gain, x0, tau=tau))

    def rate(self, t, x, u):
        return (-x + self.synaptic_input(x) + u) / self.tau


@component
class DiscreteHopfield(HopfieldNet):
    weights: jnp.ndarray
    bias: jnp.ndarray
    gain: jnp.ndarray
    x0: jnp.ndarray
    world: World
    p: jnp.ndarray

    discrete_time = True

    @factory("plant")
    @classmethod
    def create(cls, weights=DEFAULT_WEIGHTS, bias=0.0, p=0.5, gain: float = 1.0,
               x0=(0.3, -0.5)):
        values = numeric_array("p", p)
        if not np.all((values >= 0) & (values < 1)):
            raise ConfigError("p", f"must be in [0, 1) for every neuron, got {show(p)}")
        return cls(**cls.parameters(weights, bias, gain, x0, p=p))

    def rate(self, t, x, u):
        return self.p * x + self.synaptic_input(x) + u

    def energy_weights(self):
        return 1 - self.p
