"""What every rigid mechanical plant shares (CATALOG 1.1, 1.3, 1.4):

``M(q) qddot + Vm(q, qdot) qdot + G(q) + F(qdot) + tau_d(t) = tau``

A *model* holds the rigid-body terms for one set of parameters (true or estimated) and its
regressor ``Y`` with ``Y theta + known = M zeta1 + Vm zeta2 + G + F``; a :class:`MechanicalPlant`
is the true model plus what the world adds (bounded disturbance, payload change, sensor noise).
Controllers build a *nominal* model with their own parameters, never use the plant itself.
"""

from abc import ABC, abstractmethod

import jax.numpy as jnp

from nnfbctl.kernel.errors import ConfigError, per_entry
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.protocols import ARBITRARY, Plant
from nnfbctl.kernel.pytree import component, leaf, replace
from nnfbctl.kernel.types import Measurement
from nnfbctl.plants.world import World


def solve_inertia(M, b):
    """``M^{-1} b`` for the symmetric positive definite inertia matrix (closed form for 2 x 2)."""
    if M.shape == (1, 1):
        return b / M[0, 0]
    if M.shape == (2, 2):
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        return jnp.stack([M[1, 1] * b[0] - M[0, 1] * b[1], M[0, 0] * b[1] - M[1, 0] * b[0]]) / det
    return jnp.linalg.solve(M, b)


def joint_values(value, n, key=None):
    """A per-joint value as a NumPy array of ``n``: a scalar for every joint, or a list of
    ``n``."""
    return per_entry(key, value, n)


def joint_vector(value, n, key=None):
    """A per-joint value (:func:`joint_values`) as a component's leaf."""
    return leaf(joint_values(value, n, key))


class RigidBodyModel(ABC):
    """A model ``M qddot + Vm qdot + G + F = tau`` (the ``rigid_body_model`` capability); gives
    the terms built from its ``M``, ``Vm``, ``G``, ``F``.

    ``regressor(q, qdot, zeta1, zeta2, friction)`` and ``known_terms(q, qdot, zeta1, zeta2)``
    satisfy ``Y theta + known = M zeta1 + Vm zeta2 + G + F`` for the parameters
    ``parameter_names(friction)``, whose true values are ``parameter_vector(friction)``.
    ``payload_parameter`` names the mass that a payload adds to (``None``: no payload),
    ``mass_parameters`` the link masses, ``revolute_joints`` the indices of the joints that are
    angles (the NN input preprocessing of 002 eq. 33).
    """

    payload_parameter = None
    mass_parameters = ()
    revolute_joints = ()
    units = {}  # of q, qdot, tau and the drawing's "length" (arbitrary where left out)

    @property
    @abstractmethod
    def n_joints(self) -> int: ...

    @abstractmethod
    def M(self, q): ...

    @abstractmethod
    def Vm(self, q, qdot): ...

    @abstractmethod
    def G(self, q): ...

    @abstractmethod
    def F(self, qdot): ...

    @abstractmethod
    def regressor(self, q, qdot, zeta1, zeta2, friction=False): ...

    @abstractmethod
    def parameter_names(self, friction=False): ...

    @abstractmethod
    def parameter_vector(self, friction=False): ...

    def joint_positions(self, q):
        """Points of the mechanism in the plane for drawing it, or ``None``."""
        return None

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

    def parameter_values(self, names):
        return [getattr(self, name) for name in names]

    def with_parameters(self, names, values):
        """A copy with the named parameters replaced (an estimated, nominal model)."""
        return replace(self, **{name: leaf(v) for name, v in zip(names, values)})


ARM_UNITS = {"q": "rad", "qdot": "rad/s", "tau": "N·m", "length": "m"}
"""The SI units of an arm of revolute joints (angles in rad, torques in N·m, lengths in m)."""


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


@component
class MechanicalPlant(Plant):
    """State ``x = [q, qdot]``; input ``tau`` (one per joint); outputs ``q`` and ``qdot``. The
    :class:`~nnfbctl.plants.world.World` adds the disturbance ``tau_d`` to the input, the
    payload to the model's payload parameter and the sensors' noise to the measurement."""

    model: object
    q0: jnp.ndarray
    qdot0: jnp.ndarray
    world: World

    capabilities = frozenset({"rigid_body_model", "acceleration"})

    @property
    def units(self):
        return {k: v for k, v in self.model.units.items() if k != "length"}

    @property
    def drawing_unit(self):
        return self.model.units.get("length", ARBITRARY)

    @classmethod
    def create(cls, model, q0=0.0, qdot0=0.0):
        n = model.n_joints
        return cls(model, joint_vector(q0, n, "q0"), joint_vector(qdot0, n, "qdot0"),
                   World.ideal(n))

    def with_world(self, world):
        name = self.model.payload_parameter
        if world.has_payload:
            mass = self.model.parameter_values((name,))[0] + world.payload_mass
            if mass <= 0:
                raise ConfigError("world.payload_mass", f"would make {name} = {float(mass):g} <= 0")
        return replace(self, world=world)

    @property
    def n_joints(self):
        return self.model.n_joints

    @property
    def payload_parameter(self):
        return self.model.payload_parameter

    @property
    def state_names(self):
        n = self.n_joints
        return tuple(f"q_{i + 1}" for i in range(n)) + tuple(f"qdot_{i + 1}" for i in range(n))

    def initial_state(self):
        return jnp.concatenate([self.q0, self.qdot0])

    def model_at(self, t):
        """The true model at time ``t`` (the payload is added once its time has come)."""
        if not self.world.has_payload:
            return self.model
        name = self.model.payload_parameter
        mass = self.model.parameter_values((name,))[0] + self.world.payload_at(t)
        return self.model.with_parameters((name,), (mass,))

    def split(self, x):
        n = self.n_joints
        return x[:n], x[n:]

    def drawing(self, q):
        return self.model.joint_positions(q)

    def dynamics(self, t, x, tau):
        q, qdot = self.split(x)
        qddot = self.model_at(t).forward_dynamics(q, qdot, tau - self.world.disturbance(t))
        return jnp.concatenate([qdot, qddot])

    def acceleration(self, x_dot):
        return x_dot[self.n_joints:]

    def measure(self, t, x):
        q, qdot = self.split(x)
        noise = self.world.sensor_noise(t, {"q": q.shape[0], "qdot": qdot.shape[0]})
        if noise is not None:
            q, qdot = q + noise["q"], qdot + noise["qdot"]
        measured = self.measured_outputs
        return Measurement(q if "q" in measured else None, qdot if "qdot" in measured else None)

    def true_measurement(self, x):
        return Measurement(*self.split(x))
