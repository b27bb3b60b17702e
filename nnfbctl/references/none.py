"""What a plant without a tracked coordinate gets as its reference (an open-loop system,
``Plant.position_output`` ``None``): nothing to compare with, nothing logged. It is not a config
option; the build gives it to such a plant whatever ``reference`` the config names."""

import jax.numpy as jnp

from nnfbctl.kernel.protocols import Reference
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.types import ReferenceSample


@component
class NoReference(Reference):
    @property
    def n_joints(self):
        return 0

    def __call__(self, t):
        empty = jnp.zeros(0)
        return ReferenceSample(empty, empty, empty)

    def logged(self, sample):
        return {}
