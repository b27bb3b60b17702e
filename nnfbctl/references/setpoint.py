"""Constant set-point ``qd(t) = q_set`` (CATALOG 2): no excitation, for the no-PE experiments."""

import jax.numpy as jnp

from nnfbctl.kernel.protocols import Reference
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.kernel.types import ReferenceSample
from nnfbctl.references.sinusoid import joint_array


@component
class SetPoint(Reference):
    value: jnp.ndarray

    @factory("reference")
    @classmethod
    def create(cls, value=0.0, n_joints=2):
        return cls(joint_array("value", value, n_joints))

    @property
    def n_joints(self):
        return self.value.shape[-1]

    def __call__(self, t):
        zero = jnp.zeros_like(self.value)
        return ReferenceSample(self.value, zero, zero)
