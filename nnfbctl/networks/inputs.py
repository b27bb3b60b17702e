"""The NN input vector of Lewis's robot controllers, plain or preprocessed.

``plain`` (002 eq. 22, with a bias unit): ``x = [1, e, edot, qd, qd', qd'']``.

``preprocessed`` (002 eq. 33): ``x = [1, zeta1, zeta2, cos q_r, sin q_r, q_p, qdot, sgn(qdot)]``
with ``q_r`` the revolute joints (the angles enter the dynamics only through their cos and sin)
and ``q_p`` the others, ``zeta1 = qd'' + Lam edot``, ``zeta2 = qd' + Lam e``. The seed's
extraction prints the last two entries as ``q, sgn(q)``; they are the arguments of the friction
term ``F(qdot)`` (002 text after eq. 33, CATALOG 3.4), so ``qdot`` is used.

The plant's model names its revolute joints (``revolute_joints``); a plant without a model
cannot take the preprocessed input.
"""

from dataclasses import dataclass

import jax.numpy as jnp

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.protocols import require
from nnfbctl.networks.sigmoid import with_bias

KINDS = ("plain", "preprocessed")


def plain_input(e, edot, ref):
    """``x = [1, e, edot, qd, qd', qd'']`` (002 eq. 22, with a bias unit)."""
    return with_bias(jnp.concatenate([e, edot, ref.qd, ref.qd_dot, ref.qd_ddot]))


@dataclass(frozen=True)
class NNInput:
    """Which input vector a controller's net sees (hashable: a static field of a controller)."""

    kind: str = "plain"
    revolute: tuple = ()  # indices of the revolute joints (preprocessed only)

    @classmethod
    def create(cls, kind, plant, key="input"):
        if kind not in KINDS:
            raise ConfigError(key, f"must be one of {', '.join(KINDS)}, got {kind!r}")
        if kind == "plain":
            return cls()
        require(plant, "rigid_body_model", key,
                "input=preprocessed (the model names the revolute joints; else input=plain)")
        return cls(kind, tuple(plant.model.revolute_joints))

    def size(self, n):
        """Length of ``x`` (with the bias unit) for ``n`` joints."""
        if self.kind == "plain":
            return 5 * n + 1
        return 1 + 5 * n + len(self.revolute)

    def __call__(self, meas, ref, err):
        """``x`` from the measurement, the reference sample and the errors
        (:func:`nnfbctl.controllers.base.filtered_errors`)."""
        if self.kind == "plain":
            return plain_input(err.e, err.edot, ref)
        return with_bias(jnp.concatenate([err.zeta1, err.zeta2, self.joint_features(meas.q),
                                          meas.qdot, jnp.sign(meas.qdot)]))

    def joint_features(self, q):
        """``q`` itself (plain), or ``[cos q_r, sin q_r, q_p]`` (preprocessed, 002 eq. 33)."""
        if self.kind == "plain":
            return q
        others = [i for i in range(q.shape[0]) if i not in self.revolute]
        return jnp.stack([*(jnp.cos(q[i]) for i in self.revolute),
                          *(jnp.sin(q[i]) for i in self.revolute), *(q[i] for i in others)])

    def joint_feature_count(self, n):
        return n if self.kind == "plain" else n + len(self.revolute)
