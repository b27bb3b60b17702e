"""Constant set-point ``qd(t) = q_set`` (CATALOG 2): no excitation, for the no-PE experiments;
with ``step_time`` a step from ``initial`` to ``q_set`` at that time (a step response: ``qd``
jumps, its derivatives are zero)."""

import jax.numpy as jnp

from nnfbctl.kernel.errors import require_nonnegative
from nnfbctl.kernel.protocols import Reference
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.kernel.types import ReferenceSample
from nnfbctl.references.sinusoid import joint_array


@component
class SetPoint(Reference):
    value: jnp.ndarray
    initial: jnp.ndarray  # qd before the step
    step_time: float

    @factory("reference")
    @classmethod
    def create(cls, value=0.0, n_joints=2, step_time: float = 0.0, initial=0.0):
        """``value`` (per joint) from ``step_time`` on, ``initial`` before it."""
        require_nonnegative("step_time", step_time)
        return cls(joint_array("value", value, n_joints), joint_array("initial", initial,
                                                                       n_joints),
                   float(step_time))

    @property
    def n_joints(self):
        return self.value.shape[-1]

    def __call__(self, t):
        zero = jnp.zeros_like(self.value)
        return ReferenceSample(jnp.where(t < self.step_time, self.initial, self.value), zero,
                               zero)
