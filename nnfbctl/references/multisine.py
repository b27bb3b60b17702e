"""Sum of sinusoids for persistent excitation (CATALOG 2; 000 PE condition):
``qd_i(t) = sum_k A_ki sin(w_ki t + phi_ki) + c_i``, each term the law of
:func:`~nnfbctl.references.sinusoid.sine_wave`, derivatives analytic.

A reference of ``m`` distinct nonzero frequencies is persistently exciting of order ``2 m``
(K. J. Astrom and B. Wittenmark, *Adaptive Control*, 2nd ed., 1995, Sec. 2.4): the regressor of
a plant linear in its parameters can identify up to ``2 m`` of them, where one sinusoid
identifies two and a set-point one.
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import ConfigError, numeric_array, show
from nnfbctl.kernel.protocols import Reference
from nnfbctl.kernel.pytree import component, leaf
from nnfbctl.kernel.registry import factory
from nnfbctl.kernel.types import ReferenceSample
from nnfbctl.references.sinusoid import joint_array, sine_wave


def term_array(key, value, n):
    """Values per term and joint as a ``(terms, n)`` array: a number (every term of every
    joint), a list of numbers (one per term, the same on every joint) or a list of per-joint
    lists of terms (for a plant with fewer joints, its first ``n`` lists are used)."""
    allowed = (f"a number, a list with one number per term, or a list of at least {n} such "
               "lists (one per joint)")
    arr = numeric_array(key, value, allowed=allowed)
    if arr.ndim == 2 and arr.shape[0] > n:
        arr = arr[:n]
    if arr.ndim > 2 or (arr.ndim == 2 and arr.shape[0] not in (1, n)):
        raise ConfigError(key, f"must be {allowed}, got {show(value)}")
    arr = np.reshape(arr, (1, 1)) if arr.ndim == 0 else np.atleast_2d(arr).T
    if arr.shape[0] == 0:
        raise ConfigError(key, f"must have at least one term, got {show(value)}")
    return arr


def terms(values, n):
    """The term arrays of ``values`` (a dict key -> config value), each ``(terms, n)``; the
    number of terms is that of the longest, and a key with a single term uses it for all."""
    arrays = {key: term_array(key, value, n) for key, value in values.items()}
    count = max(arr.shape[0] for arr in arrays.values())
    for key, arr in arrays.items():
        if arr.shape[0] not in (1, count):
            longest = next(k for k, a in arrays.items() if a.shape[0] == count)
            raise ConfigError(key, f"must have one value per term ({count}, as {longest} "
                              f"has) or a single one, got {arr.shape[0]}: {show(values[key])}")
    return {key: leaf(arr, shape=(count, n)) for key, arr in arrays.items()}


@component
class MultiSine(Reference):
    amplitude: jnp.ndarray  # (terms, joints), as frequency and phase
    frequency: jnp.ndarray
    phase: jnp.ndarray
    offset: jnp.ndarray  # (joints,)

    @factory("reference")
    @classmethod
    def create(cls, amplitude=(1.0,), frequency=(1.0,), phase=0.0, offset=0.0, n_joints=2):
        values = {"amplitude": amplitude, "frequency": frequency, "phase": phase}
        return cls(**terms(values, n_joints), offset=joint_array("offset", offset, n_joints))

    @property
    def n_joints(self):
        return self.offset.shape[-1]

    def __call__(self, t):
        wave, rate, curvature = sine_wave(self.amplitude, self.frequency, self.phase, t)
        return ReferenceSample(qd=wave.sum(axis=0) + self.offset, qd_dot=rate.sum(axis=0),
                               qd_ddot=curvature.sum(axis=0))
