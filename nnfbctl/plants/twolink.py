"""Two-link planar arm with point masses at the link ends (CATALOG 1.1; 002 eq. 2, 003, 004).

    M11 = (m1 + m2) a1^2 + m2 a2^2 + 2 m2 a1 a2 cos q2
    M12 = M21 = m2 a2^2 + m2 a1 a2 cos q2,   M22 = m2 a2^2
    Vm  = m2 a1 a2 sin q2 [[-qdot2, -(qdot1 + qdot2)], [qdot1, 0]]
    G   = [(m1 + m2) g a1 cos q1 + m2 g a2 cos(q1 + q2),  m2 g a2 cos(q1 + q2)]
    F   = Fv qdot + Fc sign(qdot)

Angles are measured from the horizontal, so gravity acts through ``cos``.
"""

import jax.numpy as jnp

from nnfbctl.kernel.errors import require_nonnegative, require_positive
from nnfbctl.kernel.pytree import component, leaf, static
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import ARM_UNITS, MechanicalPlant, RigidBodyModel, joint_values

MASSES = ("m1", "m2")
FRICTION = ("fv1", "fv2", "fc1", "fc2")


@component
class TwoLinkModel(RigidBodyModel):
    """Rigid-body terms of the two-link arm for one set of parameters (true or estimated)."""

    units = ARM_UNITS

    m1: jnp.ndarray
    m2: jnp.ndarray
    a1: jnp.ndarray
    a2: jnp.ndarray
    g: jnp.ndarray
    fv1: jnp.ndarray
    fv2: jnp.ndarray
    fc1: jnp.ndarray
    fc2: jnp.ndarray
    n_joints: int = static(2)

    payload_parameter = "m2"
    mass_parameters = MASSES
    revolute_joints = (0, 1)

    @classmethod
    def create(cls, m1=0.8, m2=2.3, a1=1.0, a2=1.0, g=9.8, fv=0.0, fc=0.0):
        fv, fc = joint_values(fv, 2), joint_values(fc, 2)
        values = (m1, m2, a1, a2, g, fv[0], fv[1], fc[0], fc[1])
        return cls(*(leaf(v) for v in values))

    @property
    def fv(self):
        return jnp.stack([self.fv1, self.fv2])

    @property
    def fc(self):
        return jnp.stack([self.fc1, self.fc2])

    def M(self, q):
        m1, m2, a1, a2 = self.m1, self.m2, self.a1, self.a2
        c2 = jnp.cos(q[1])
        m22 = m2 * a2**2
        m12 = m22 + m2 * a1 * a2 * c2
        m11 = (m1 + m2) * a1**2 + m22 + 2 * m2 * a1 * a2 * c2
        return jnp.array([[m11, m12], [m12, m22]])

    def Vm(self, q, qdot):
        h = self.m2 * self.a1 * self.a2 * jnp.sin(q[1])
        return h * jnp.array([[-qdot[1], -(qdot[0] + qdot[1])], [qdot[0], 0.0]])

    def G(self, q):
        c1, c12 = jnp.cos(q[0]), jnp.cos(q[0] + q[1])
        g2 = self.m2 * self.g * self.a2 * c12
        return jnp.stack([(self.m1 + self.m2) * self.g * self.a1 * c1 + g2, g2])

    def F(self, qdot):
        return self.fv * qdot + self.fc * jnp.sign(qdot)

    def potential_energy(self, q):
        s1, s12 = jnp.sin(q[0]), jnp.sin(q[0] + q[1])
        return (self.m1 + self.m2) * self.g * self.a1 * s1 + self.m2 * self.g * self.a2 * s12

    @property
    def masses(self):
        return jnp.stack([self.m1, self.m2])

    def mass_regressor(self, q, qdot, zeta1, zeta2):
        """``Y`` with ``Y [m1, m2] = M zeta1 + Vm zeta2 + G`` (CATALOG 3.2; 004, Slotine & Li)."""
        a1, a2, g = self.a1, self.a2, self.g
        c1, c2, s2 = jnp.cos(q[0]), jnp.cos(q[1]), jnp.sin(q[1])
        c12 = jnp.cos(q[0] + q[1])
        y11 = a1**2 * zeta1[0] + g * a1 * c1
        y12 = (
            (a1**2 + a2**2 + 2 * a1 * a2 * c2) * zeta1[0]
            + (a2**2 + a1 * a2 * c2) * zeta1[1]
            - a1 * a2 * s2 * (qdot[1] * zeta2[0] + (qdot[0] + qdot[1]) * zeta2[1])
            + g * a1 * c1
            + g * a2 * c12
        )
        y22 = (
            (a2**2 + a1 * a2 * c2) * zeta1[0]
            + a2**2 * zeta1[1]
            + a1 * a2 * s2 * qdot[0] * zeta2[0]
            + g * a2 * c12
        )
        return jnp.array([[y11, y12], [jnp.zeros_like(y11), y22]])

    def parameter_names(self, friction=False):
        return MASSES + (FRICTION if friction else ())

    def parameter_vector(self, friction=False):
        return jnp.stack([getattr(self, name) for name in self.parameter_names(friction)])

    def regressor(self, q, qdot, zeta1, zeta2, friction=False):
        """Mass regressor, with the friction columns ``diag(qdot)``, ``diag(sign qdot)`` for
        ``[fv1, fv2, fc1, fc2]`` when friction is estimated."""
        Y = self.mass_regressor(q, qdot, zeta1, zeta2)
        if not friction:
            return Y
        return jnp.concatenate([Y, jnp.diag(qdot), jnp.diag(jnp.sign(qdot))], axis=1)

    def known_terms(self, q, qdot, zeta1, zeta2):
        return jnp.zeros(2)

    def joint_positions(self, q):
        """Base, elbow and tip in the plane, shape (3, 2), for drawing the arm."""
        elbow = self.a1 * jnp.stack([jnp.cos(q[0]), jnp.sin(q[0])])
        tip = elbow + self.a2 * jnp.stack([jnp.cos(q[0] + q[1]), jnp.sin(q[0] + q[1])])
        return jnp.stack([jnp.zeros(2), elbow, tip])


class TwoLinkArm:
    """``plant=twolink``: the two-link arm as a :class:`MechanicalPlant`."""

    @factory("plant")
    @staticmethod
    def create(m1: float = 0.8, m2: float = 2.3, a1: float = 1.0, a2: float = 1.0,
               g: float = 9.8, q0=(0.0, 0.0), qdot0=(0.0, 0.0), friction_viscous=(0.0, 0.0),
               friction_coulomb=(0.0, 0.0)):
        for key, value in (("m1", m1), ("m2", m2), ("a1", a1), ("a2", a2)):
            require_positive(key, value)
        friction = {"friction_viscous": friction_viscous, "friction_coulomb": friction_coulomb}
        friction = {key: joint_values(value, 2, key) for key, value in friction.items()}
        for key, value in (("g", g), *friction.items()):
            require_nonnegative(key, value)
        model = TwoLinkModel.create(m1, m2, a1, a2, g, *friction.values())
        return MechanicalPlant.create(model, q0, qdot0)
