"""Per-joint sinusoid ``qd_i(t) = A_i sin(w_i t + phi_i) + c_i`` (CATALOG 2), derivatives analytic.

Presets: ``lewis`` (qd = (sin t, cos t), 000/002), ``ishihara``
(qd = 0.1 (cos pi t, sin pi t), 003), ``sin`` (qd = (sin t, sin t), 004).
"""

import math

import jax.numpy as jnp

from nnfbctl.kernel.errors import ConfigError, numeric_array, show
from nnfbctl.kernel.protocols import Reference
from nnfbctl.kernel.pytree import component, leaf
from nnfbctl.kernel.registry import factory
from nnfbctl.kernel.types import ReferenceSample


def joint_array(key, value, n):
    """A per-joint parameter: a scalar is used for every joint; a list gives one value per joint
    and, for a plant with fewer joints, its first ``n`` entries are used (so the two-joint
    presets drive a one-DOF plant with their first joint's signal)."""
    allowed = f"a number or a list of at least {n} numbers"
    arr = numeric_array(key, value, allowed=allowed)
    if arr.ndim == 1 and arr.shape[0] > n:
        arr = arr[:n]
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] not in (1, n)):
        raise ConfigError(key, f"must be {allowed}, got {show(value)}")
    return leaf(arr, shape=(n,))


def sine_wave(amplitude, frequency, phase, t):
    """``A sin(w t + phi)`` and its first two time derivatives, elementwise."""
    angle = frequency * t + phase
    s, c = jnp.sin(angle), jnp.cos(angle)
    return amplitude * s, amplitude * frequency * c, -amplitude * frequency**2 * s


@component
class Sinusoid(Reference):
    amplitude: jnp.ndarray
    frequency: jnp.ndarray
    phase: jnp.ndarray
    offset: jnp.ndarray

    @factory("reference")
    @classmethod
    def create(cls, amplitude=1.0, frequency=1.0, phase=0.0, offset=0.0, n_joints=2):
        values = {"amplitude": amplitude, "frequency": frequency, "phase": phase,
                  "offset": offset}
        return cls(*(joint_array(key, v, n_joints) for key, v in values.items()))

    @classmethod
    def lewis(cls):
        return cls.create(phase=(0.0, math.pi / 2))

    @property
    def n_joints(self):
        return self.amplitude.shape[-1]

    def __call__(self, t):
        wave, rate, curvature = sine_wave(self.amplitude, self.frequency, self.phase, t)
        return ReferenceSample(qd=wave + self.offset, qd_dot=rate, qd_ddot=curvature)
