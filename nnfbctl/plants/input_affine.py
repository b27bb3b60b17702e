"""Input-affine plants ``x' = f(x) + g(x) u + k(x) d`` (or the map ``x_{k+1} = f(x_k) +
g(x_k) u_k`` of a discrete-time one): the systems 001's optimal and learning designs are posed
on (CATALOG 1.9, 1.10; the form of 001's HJB, HJI and ADP sections).

A subclass defines :meth:`drift` ``f``, :meth:`input_gain` ``g`` (``n x m``) and, if a
disturbance enters, :meth:`disturbance_gain` ``k`` (``n x q``). The design methods of
``nnfb design`` read these (evaluated over a mesh of states at once); ``nnfb run`` integrates
``f(x) + g(x) sat(u)``, where ``sat`` clips each input to ``u_max`` when the plant has one
(the constrained-input plant of 1.10) and the world's disturbance adds to ``u`` as on every
plant. The state is the output ``x``; nothing is tracked (a regulation problem, ``x -> 0``).
"""

from abc import abstractmethod

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.linalg import mv
from nnfbctl.plants.state_space import StateSpacePlant


class InputAffinePlant(StateSpacePlant):
    """Fields every subclass has: ``x0`` and ``world``; a plant with bounded inputs returns
    its bounds from :meth:`input_limit` (its field ``u_max``, ``inf`` where an input is not
    bounded)."""

    capabilities = frozenset({"input_affine"})

    @property
    def n_states(self):
        return self.x0.shape[0]

    @property
    def n_inputs(self):
        return self.input_gain(self.x0).shape[1]

    @property
    def n_disturbances(self):
        k = self.disturbance_gain(self.x0)
        return 0 if k is None else k.shape[1]

    @abstractmethod
    def drift(self, x):
        """``f(x)``."""

    @abstractmethod
    def input_gain(self, x):
        """``g(x)``, ``n x m``."""

    def disturbance_gain(self, x):
        """``k(x)``, ``n x q``, or ``None`` where no disturbance channel is modelled."""
        return None

    def input_limit(self):
        """``u_max`` per input (``inf`` where one is not bounded), or ``None`` for a plant
        whose inputs are never bounded."""
        return None

    @property
    def input_bound(self):
        """``u_max`` (a number per input), or ``None`` where no input is bounded."""
        bound = self.input_limit()
        return None if bound is None or not np.isfinite(bound).any() else bound

    def saturate(self, u):
        bound = self.input_limit()
        return u if bound is None else jnp.clip(u, -bound, bound)

    def rate(self, t, x, u):
        return self.drift(x) + mv(self.input_gain(x), self.saturate(u))
