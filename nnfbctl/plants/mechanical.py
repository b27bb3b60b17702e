"""What every rigid mechanical plant shares (CATALOG 1.1, 1.3, 1.4):

``M(q) qddot + Vm(q, qdot) qdot + G(q) + F(qdot) + tau_d(t) = tau``

A *model* holds the rigid-body terms for one set of parameters (true or estimated) and its
regressor ``Y`` with ``Y theta + known = M zeta1 + Vm zeta2 + G + F``; a :class:`MechanicalPlant`
is the true model plus what the world adds (bounded disturbance, payload change, sensor noise).
Controllers build a *nominal* model with their own parameters, never use the plant itself.
"""

import jax.numpy as jnp

from nnfbctl.errors import (
    ConfigError,
    numeric_array,
    require_nonnegative,
    require_positive,
    require_seed,
    show,
)
from nnfbctl.linalg import mv
from nnfbctl.noise import held_normal, held_uniform, key_from_seed
from nnfbctl.pytree import component, replace, static
from nnfbctl.types import Measurement


def solve_inertia(M, b):
    """``M^{-1} b`` for the symmetric positive definite inertia matrix (closed form for 2 x 2)."""
    if M.shape == (1, 1):
        return b / M[0, 0]
    if M.shape == (2, 2):
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        return jnp.stack([M[1, 1] * b[0] - M[0, 1] * b[1], M[0, 0] * b[1] - M[1, 0] * b[0]]) / det
    return jnp.linalg.solve(M, b)


def joint_vector(value, n, key=None):
    """A per-joint value: a scalar for every joint, or a list of ``n``."""
    arr = numeric_array(key, value, allowed=f"a number or a list of {n}")
    if arr.ndim > 1 or arr.size not in (1, n):
        raise ConfigError(key, f"must be a number or a list of {n}, got {show(value)}")
    return jnp.broadcast_to(jnp.asarray(arr), (n,))


class RigidBodyModel:
    """Mixin for a model offering ``M``, ``Vm``, ``G``, ``F``; gives the terms built from them.

    A model also offers ``regressor(q, qdot, zeta1, zeta2, friction)`` and
    ``known_terms(q, qdot, zeta1, zeta2)`` with ``Y theta + known = M zeta1 + Vm zeta2 + G + F``
    for the parameters ``parameter_names(friction)``, whose true values are
    ``parameter_vector(friction)``.
    """

    def forward_dynamics(self, q, qdot, tau):
        """``qddot = M^{-1} (tau - Vm qdot - G - F)``."""
        rhs = tau - mv(self.Vm(q, qdot), qdot) - self.G(q) - self.F(qdot)
        return solve_inertia(self.M(q), rhs)

    def inverse_dynamics(self, q, qdot, qddot):
        """``tau = M qddot + Vm qdot + G + F``."""
        return mv(self.M(q), qddot) + mv(self.Vm(q, qdot), qdot) + self.G(q) + self.F(qdot)

    def lewis_f(self, q, qdot, zeta1, zeta2):
        """``f = M zeta1 + Vm zeta2 + G + F`` (002 eq. 21), the function every tracking
        controller of the sources estimates."""
        return mv(self.M(q), zeta1) + mv(self.Vm(q, qdot), zeta2) + self.G(q) + self.F(qdot)

    def kinetic_energy(self, q, qdot):
        return 0.5 * qdot @ self.M(q) @ qdot

    def known_terms(self, q, qdot, zeta1, zeta2):
        return jnp.zeros_like(q)

    def with_parameters(self, names, values):
        """A copy with the named parameters replaced (an estimated, nominal model)."""
        return replace(self, **{name: jnp.asarray(v, float) for name, v in zip(names, values)})


class UnitInertiaModel(RigidBodyModel):
    """A one-DOF model ``yddot + F(ydot) + G(y) = u`` (``M = 1``, ``Vm = 0``) whose parameters
    ``PARAMETERS`` enter linearly; the unit-inertia term ``zeta1`` is the known part of ``f``."""

    PARAMETERS = ()

    def M(self, q):
        return jnp.ones((1, 1))

    def Vm(self, q, qdot):
        return jnp.zeros((1, 1))

    def parameter_names(self, friction=False):
        return self.PARAMETERS

    def parameter_vector(self, friction=False):
        return jnp.stack([getattr(self, name) for name in self.PARAMETERS])

    def known_terms(self, q, qdot, zeta1, zeta2):
        return zeta1


DISTURBANCES = ("none", "sine", "noise")


@component
class Disturbance:
    """Bounded disturbance torque ``tau_d(t)``: none, ``amplitude sin(frequency t)``, or seeded
    uniform noise in ``[-amplitude, amplitude]`` held over ``period``."""

    amplitude: jnp.ndarray
    frequency: jnp.ndarray
    key: jnp.ndarray
    period: float
    kind: str = static("none")

    def __call__(self, t):
        if self.kind == "none":
            return jnp.zeros_like(self.amplitude)
        if self.kind == "sine":
            return self.amplitude * jnp.sin(self.frequency * t)
        return self.amplitude * held_uniform(self.key, t, self.period, self.amplitude.shape)


@component
class MechanicalPlant:
    """State ``x = [q, qdot]``; input ``tau``. At ``payload_time`` the last link's mass grows by
    ``payload_mass`` (004, "sudden load change"). Measurements carry seeded Gaussian noise of
    standard deviation ``noise_q`` and ``noise_qdot``, held over ``noise_period``."""

    model: object
    q0: jnp.ndarray
    qdot0: jnp.ndarray
    disturbance: Disturbance
    payload_mass: float
    payload_time: float
    noise_q: float
    noise_qdot: float
    noise_key: jnp.ndarray
    noise_period: float
    has_payload: bool = static(False)
    has_noise: bool = static(False)

    @classmethod
    def create(cls, model, q0=0.0, qdot0=0.0, disturbance="none", disturbance_amplitude=0.0,
               disturbance_frequency=1.0, disturbance_period=0.01, payload_mass=0.0,
               payload_time=0.0, noise_q=0.0, noise_qdot=0.0, noise_period=1e-3, seed=0):
        n = model.n_joints
        for key, value in (("noise_q", noise_q), ("noise_qdot", noise_qdot),
                           ("payload_time", payload_time)):
            require_nonnegative(key, value)
        for key, value in (("disturbance_period", disturbance_period),
                           ("noise_period", noise_period)):
            require_positive(key, value)
        require_seed("seed", seed)
        if disturbance not in DISTURBANCES:
            raise ConfigError("disturbance",
                              f"must be one of {list(DISTURBANCES)}, got {disturbance!r}")
        if payload_mass and not hasattr(model, "payload_parameter"):
            raise ConfigError("payload_mass", "this plant has no payload")
        dist = Disturbance(joint_vector(disturbance_amplitude, n, "disturbance_amplitude"),
                           joint_vector(disturbance_frequency, n, "disturbance_frequency"),
                           key_from_seed(seed + 1), jnp.asarray(disturbance_period, float),
                           kind=disturbance)
        return cls(model, joint_vector(q0, n, "q0"), joint_vector(qdot0, n, "qdot0"), dist,
                   jnp.asarray(payload_mass, float), jnp.asarray(payload_time, float),
                   jnp.asarray(noise_q, float), jnp.asarray(noise_qdot, float),
                   key_from_seed(seed), jnp.asarray(noise_period, float),
                   has_payload=payload_mass != 0.0, has_noise=noise_q > 0 or noise_qdot > 0)

    @property
    def n_joints(self):
        return self.model.n_joints

    @property
    def state_names(self):
        n = self.n_joints
        return tuple(f"q_{i + 1}" for i in range(n)) + tuple(f"qdot_{i + 1}" for i in range(n))

    def initial_state(self):
        return jnp.concatenate([self.q0, self.qdot0])

    def model_at(self, t):
        """The true model at time ``t`` (the payload is added once its time has come)."""
        if not self.has_payload:
            return self.model
        name = self.model.payload_parameter
        mass = getattr(self.model, name) + jnp.where(t >= self.payload_time, self.payload_mass, 0.0)
        return replace(self.model, **{name: mass})

    def split(self, x):
        n = self.n_joints
        return x[:n], x[n:]

    def dynamics(self, t, x, tau):
        q, qdot = self.split(x)
        qddot = self.model_at(t).forward_dynamics(q, qdot, tau - self.disturbance(t))
        return jnp.concatenate([qdot, qddot])

    def acceleration(self, x_dot):
        return x_dot[self.n_joints:]

    def measure(self, t, x):
        q, qdot = self.split(x)
        if self.has_noise:
            n = self.n_joints
            w = held_normal(self.noise_key, t, self.noise_period, (2 * n,))
            q = q + self.noise_q * w[:n]
            qdot = qdot + self.noise_qdot * w[n:]
        return Measurement(q, qdot)

    def true_measurement(self, x):
        return Measurement(*self.split(x))
