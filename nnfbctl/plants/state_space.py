"""What the sources' open-loop dynamical systems share (CATALOG 1.11): a state-space plant
``x' = f(x) + B u`` (or the map ``x_{k+1} = f(x_k) + g(x_k) u_k`` of a discrete-time one) whose
outputs are named pieces of its state, in a :class:`~nnfbctl.plants.world.World` that adds its
disturbance to the input and its sensor noise to the outputs (there is no payload).

A subclass holds its parameters, ``x0`` and ``world`` as fields and defines :meth:`output_parts`
(the outputs by name, in :attr:`outputs` order), :meth:`rate` (or the next state, for a
``discrete_time`` plant) and, optionally, :meth:`invariants`: the quantities its claims are
about (a first integral, an energy, a distance to an equilibrium), logged beside the outputs.
An open-loop system tracks nothing (``position_output`` ``None``, no reference).
"""

from abc import abstractmethod
from collections import namedtuple
from functools import cache

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import ConfigError, numeric_array, per_entry, show
from nnfbctl.kernel.protocols import Plant
from nnfbctl.kernel.pytree import replace


@cache
def measurement_type(outputs):
    """The named tuple of a plant's outputs (a pytree, like
    :class:`~nnfbctl.kernel.types.Measurement`)."""
    return namedtuple("Outputs", outputs)


def state_vector(key, value, n, allowed=None):
    """A vector of ``n`` numbers (a scalar is used for every entry)."""
    return jnp.asarray(per_entry(key, value, n, allowed or f"a number or a list of {n} numbers"),
                       float)


def require_above(key, value, bound, inclusive=False):
    arr = numeric_array(key, value)
    ok = (arr >= bound) if inclusive else (arr > bound)
    if not np.all(ok):
        raise ConfigError(key, f"must be {'>=' if inclusive else '>'} {show(bound)}, "
                          f"got {show(value)}")


class StateSpacePlant(Plant):
    outputs = ("x",)
    input_name = "u"
    position_output = None

    @property
    def n_joints(self):
        return 0 if self.position_output is None else self.output_parts(self.x0)[
            self.position_output].shape[0]

    @property
    def n_inputs(self):
        return self.x0.shape[0]

    @property
    def state_names(self):
        return tuple(f"x_{i + 1}" for i in range(self.x0.shape[0]))

    def with_world(self, world):
        return replace(self, world=world)

    def initial_state(self):
        return self.x0

    def output_parts(self, x):
        return {"x": x}

    def invariants(self, x):
        return {}

    def phase_planes(self):
        """x2 against x1 for a state output ``x`` of two or more entries."""
        return (("x_1", "x_2"),) if self.outputs == ("x",) and self.x0.shape[0] >= 2 else ()

    @abstractmethod
    def rate(self, t, x, u):
        """``x'`` (or ``x_{k+1}`` for a discrete-time plant) at the input ``u``."""

    def dynamics(self, t, x, u):
        return self.rate(t, x, u - self.world.disturbance(t))

    def measure(self, t, x):
        parts = self.output_parts(x)
        noise = self.world.sensor_noise(t, {name: v.shape[0] for name, v in parts.items()})
        if noise is not None:
            parts = {name: v + noise[name] for name, v in parts.items()}
        measured = self.measured_outputs
        return measurement_type(self.outputs)(
            *(v if name in measured else None for name, v in parts.items()))

    def true_measurement(self, x):
        return measurement_type(self.outputs)(**self.output_parts(x))

    def logged_outputs(self, x):
        return {**self.output_parts(x), **self.invariants(x)}
