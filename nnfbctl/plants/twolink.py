"""Two-link planar arm with point masses at the link ends (CATALOG 1.1; 002 eq. 2, 003, 004).

``M(q) qddot + Vm(q, qdot) qdot + G(q) + F(qdot) + tau_d(t) = tau`` with

    M11 = (m1 + m2) a1^2 + m2 a2^2 + 2 m2 a1 a2 cos q2
    M12 = M21 = m2 a2^2 + m2 a1 a2 cos q2,   M22 = m2 a2^2
    Vm  = m2 a1 a2 sin q2 [[-qdot2, -(qdot1 + qdot2)], [qdot1, 0]]
    G   = [(m1 + m2) g a1 cos q1 + m2 g a2 cos(q1 + q2),  m2 g a2 cos(q1 + q2)]
    F   = Fv qdot + Fc sign(qdot)

Angles are measured from the horizontal, so gravity acts through ``cos``.
"""

import jax.numpy as jnp

from nnfbctl.errors import ConfigError, require_nonnegative, require_positive
from nnfbctl.noise import held_normal, held_uniform, key_from_seed
from nnfbctl.plants.mechanical import RigidBodyModel
from nnfbctl.pytree import component, replace, static
from nnfbctl.types import Measurement


def _as_joint_vector(value, n=2):
    return jnp.broadcast_to(jnp.asarray(value, dtype=float), (n,))


@component
class TwoLinkModel(RigidBodyModel):
    """Rigid-body terms of the two-link arm for one set of parameters (true or estimated)."""

    m1: float = 0.8
    m2: float = 2.3
    a1: float = 1.0
    a2: float = 1.0
    g: float = 9.8
    fv: jnp.ndarray = (0.0, 0.0)
    fc: jnp.ndarray = (0.0, 0.0)
    n_joints: int = static(2)
    mass_names: tuple = static(("m1", "m2"))

    @classmethod
    def create(cls, m1=0.8, m2=2.3, a1=1.0, a2=1.0, g=9.8, fv=0.0, fc=0.0):
        return cls(
            *(jnp.asarray(v, float) for v in (m1, m2, a1, a2, g)),
            fv=_as_joint_vector(fv),
            fc=_as_joint_vector(fc),
        )

    def with_masses(self, m1, m2):
        return replace(self, m1=m1, m2=m2)

    @property
    def masses(self):
        return jnp.stack([jnp.asarray(self.m1, float), jnp.asarray(self.m2, float)])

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
        return jnp.asarray(self.fv) * qdot + jnp.asarray(self.fc) * jnp.sign(qdot)

    def potential_energy(self, q):
        s1, s12 = jnp.sin(q[0]), jnp.sin(q[0] + q[1])
        return (self.m1 + self.m2) * self.g * self.a1 * s1 + self.m2 * self.g * self.a2 * s12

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
        y22 = (a2**2 + a1 * a2 * c2) * zeta1[0] + a2**2 * zeta1[1] + a1 * a2 * s2 * qdot[0] * zeta2[0]
        y22 = y22 + g * a2 * c12
        return jnp.array([[y11, y12], [jnp.zeros_like(y11), y22]])

    def joint_positions(self, q):
        """Base, elbow and tip in the plane, shape (3, 2), for drawing the arm."""
        elbow = self.a1 * jnp.stack([jnp.cos(q[0]), jnp.sin(q[0])])
        tip = elbow + self.a2 * jnp.stack([jnp.cos(q[0] + q[1]), jnp.sin(q[0] + q[1])])
        return jnp.stack([jnp.zeros(2), elbow, tip])


DISTURBANCES = ("none", "sine", "noise")


@component
class Disturbance:
    """Bounded disturbance torque ``tau_d(t)``: none, ``amplitude sin(frequency t)``, or seeded
    uniform noise in ``[-amplitude, amplitude]`` held over ``period``."""

    amplitude: jnp.ndarray = 0.0
    frequency: jnp.ndarray = 1.0
    key: jnp.ndarray = None
    period: float = 0.01
    kind: str = static("none")

    def __call__(self, t):
        if self.kind == "none":
            return jnp.zeros_like(self.amplitude)
        if self.kind == "sine":
            return self.amplitude * jnp.sin(self.frequency * t)
        return self.amplitude * held_uniform(self.key, t, self.period, self.amplitude.shape)


@component
class TwoLinkArm:
    """The plant: the true model plus what the world adds (disturbance, payload, sensor noise).

    State ``x = [q1, q2, qdot1, qdot2]``; input ``tau``. At ``payload_time`` the tip mass grows
    by ``payload_mass`` (004, "sudden load change"). Measurements carry seeded Gaussian noise
    of standard deviation ``noise_q`` and ``noise_qdot``, held over ``noise_period``.
    """

    model: TwoLinkModel
    q0: jnp.ndarray
    qdot0: jnp.ndarray
    disturbance: Disturbance
    payload_mass: float = 0.0
    payload_time: float = 0.0
    noise_q: float = 0.0
    noise_qdot: float = 0.0
    noise_key: jnp.ndarray = None
    noise_period: float = 1e-3
    has_payload: bool = static(False)
    has_noise: bool = static(False)

    n_joints = 2
    state_names = ("q_1", "q_2", "qdot_1", "qdot_2")

    @classmethod
    def create(
        cls,
        m1=0.8,
        m2=2.3,
        a1=1.0,
        a2=1.0,
        g=9.8,
        q0=(0.0, 0.0),
        qdot0=(0.0, 0.0),
        friction_viscous=(0.0, 0.0),
        friction_coulomb=(0.0, 0.0),
        disturbance="none",
        disturbance_amplitude=(0.0, 0.0),
        disturbance_frequency=(1.0, 1.0),
        disturbance_period=0.01,
        payload_mass=0.0,
        payload_time=0.0,
        noise_q=0.0,
        noise_qdot=0.0,
        noise_period=1e-3,
        seed=0,
    ):
        """Build from plain numbers (what the ``plant=twolink`` config holds)."""
        for key, value in (("m1", m1), ("m2", m2), ("a1", a1), ("a2", a2)):
            require_positive(key, value)
        for key, value in (("g", g), ("friction_viscous", friction_viscous),
                           ("friction_coulomb", friction_coulomb), ("noise_q", noise_q),
                           ("noise_qdot", noise_qdot), ("payload_time", payload_time)):
            require_nonnegative(key, value)
        if m2 + payload_mass <= 0:
            raise ConfigError("payload_mass", f"must keep m2 + payload_mass > 0, got {payload_mass}")
        if disturbance not in DISTURBANCES:
            raise ConfigError("disturbance", f"must be one of {list(DISTURBANCES)}, got {disturbance!r}")
        model = TwoLinkModel.create(m1, m2, a1, a2, g, friction_viscous, friction_coulomb)
        dist = Disturbance(
            amplitude=_as_joint_vector(disturbance_amplitude),
            frequency=_as_joint_vector(disturbance_frequency),
            key=key_from_seed(seed + 1),
            period=float(disturbance_period),
            kind=disturbance,
        )
        return cls(
            model=model,
            q0=_as_joint_vector(q0),
            qdot0=_as_joint_vector(qdot0),
            disturbance=dist,
            payload_mass=float(payload_mass),
            payload_time=float(payload_time),
            noise_q=float(noise_q),
            noise_qdot=float(noise_qdot),
            noise_key=key_from_seed(seed),
            noise_period=float(noise_period),
            has_payload=payload_mass != 0.0,
            has_noise=noise_q > 0.0 or noise_qdot > 0.0,
        )

    def initial_state(self):
        return jnp.concatenate([self.q0, self.qdot0])

    def model_at(self, t):
        """The true model at time ``t`` (the payload is added once its time has come)."""
        if not self.has_payload:
            return self.model
        m2 = self.model.m2 + jnp.where(t >= self.payload_time, self.payload_mass, 0.0)
        return replace(self.model, m2=m2)

    def dynamics(self, t, x, tau):
        q, qdot = x[:2], x[2:]
        qddot = self.model_at(t).forward_dynamics(q, qdot, tau - self.disturbance(t))
        return jnp.concatenate([qdot, qddot])

    def measure(self, t, x):
        q, qdot = x[:2], x[2:]
        if self.has_noise:
            w = held_normal(self.noise_key, t, self.noise_period, (4,))
            q = q + self.noise_q * w[:2]
            qdot = qdot + self.noise_qdot * w[2:]
        return Measurement(q, qdot)

    def positions(self, x):
        """Joint positions (3, 2) of the true arm, for the animated drawing."""
        return self.model.joint_positions(x[:2])
