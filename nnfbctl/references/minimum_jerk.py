"""Minimum-jerk point-to-point motion (CATALOG 2, smooth step).

With ``s = clip((t - t_start) / duration, 0, 1)``:
``qd = start + (goal - start) (10 s^3 - 15 s^4 + 6 s^5)``; velocity and acceleration vanish at both
ends, so the profile joins the rests before and after it smoothly.
"""

import jax.numpy as jnp

from nnfbctl.kernel.errors import require_positive
from nnfbctl.kernel.protocols import Reference
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.kernel.types import ReferenceSample
from nnfbctl.references.sinusoid import joint_array


@component
class MinimumJerk(Reference):
    start: jnp.ndarray
    goal: jnp.ndarray
    t_start: jnp.ndarray
    duration: jnp.ndarray

    @factory("reference")
    @classmethod
    def create(cls, start=0.0, goal=1.0, t_start: float = 0.0, duration: float = 2.0,
               n_joints=2):
        require_positive("duration", duration)
        return cls(
            joint_array("start", start, n_joints),
            joint_array("goal", goal, n_joints),
            jnp.asarray(t_start, float),
            jnp.asarray(duration, float),
        )

    @property
    def n_joints(self):
        return self.start.shape[-1]

    def __call__(self, t):
        s = jnp.clip((t - self.t_start) / self.duration, 0.0, 1.0)
        moving = (t > self.t_start) & (t < self.t_start + self.duration)
        shape = 10 * s**3 - 15 * s**4 + 6 * s**5
        d_shape = jnp.where(moving, (30 * s**2 - 60 * s**3 + 30 * s**4) / self.duration, 0.0)
        dd_shape = jnp.where(moving, (60 * s - 180 * s**2 + 120 * s**3) / self.duration**2, 0.0)
        span = self.goal - self.start
        return ReferenceSample(self.start + span * shape, span * d_shape, span * dd_shape)
