"""Serial planar arm of ``n`` revolute links (CATALOG 1.2), point masses or uniform rods.

One definition: the forward kinematics of the mass points (link ``k``'s mass at ``c_k`` along
the link, ``c_k = l_k`` for a point mass at its end, ``l_k / 2`` for a uniform rod, with the
rod's inertia ``I_k = m_k l_k^2 / 12`` about its centre), written with the *lever matrix*
``L`` (``L[k, s] = l_s`` for ``s < k``, ``c_k`` for ``s = k``, ``0`` beyond)::

    p_k = sum_s L[k, s] (cos phi_s, sin phi_s),    phi = T q,   T[s, i] = 1 for i <= s

(``phi`` the absolute angles).

Angles are measured from the horizontal (``twolink``'s convention), so ``n = 2`` with point
masses is ``twolink``. The Lagrangian ``K = sum_k m_k |p_k'|^2 / 2 + I_k phi_k'^2 / 2``,
``P = g sum_k m_k y_k`` gives, in the absolute angles, with the constant
``C = L^T diag(m) L`` and ``D = phi_s - phi_t``::

    M_phi = C cos D + diag(I),   Vm_phi = C sin D diag(phi'),   G_phi = g (L^T m) cos phi

(``Vm_phi`` is the Christoffel-symbol matrix ``Vm_kj = sum_i Gamma_ijk phi_i'``; Spong,
Hutchinson & Vidyasagar 2006, ch. 7, the Euler-Lagrange equations), and the joint
coordinates follow by the linear change ``phi = T q``, under which Christoffel symbols are
tensors: ``M = T^T M_phi T``, ``Vm = T^T Vm_phi T``, ``G = T^T G_phi``. Each term is ``O(n^2)``
with no derivative taken at run time; :func:`lagrangian_terms` computes the same terms from the
same kinematics by automatic differentiation (``M = sum_k m_k J_k^T J_k + ...``, ``Vm`` from
the Christoffel symbols of ``dM/dq``, ``G = dP/dq``), which the tests compare with these.

The dynamics are linear in the masses (``C``, ``I`` and ``L^T m`` are) and in the friction
coefficients, so the regressor ``Y`` of ``Y theta = M zeta1 + Vm zeta2 + G (+ F)`` is the JAX
Jacobian of ``f`` with respect to ``theta`` (Slotine & Li 1987, as 004 writes it for two links;
with friction the columns are ``diag(qdot)``, ``diag(sign qdot)``, as ``twolink``'s). Friction
is ``F = Fv qdot + Fc sign(qdot)`` per joint (CATALOG 1.1).
"""

import jax
import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import (
    ConfigError,
    require_integer,
    require_nonnegative,
    require_positive,
)
from nnfbctl.kernel.linalg import mv, spd_solve
from nnfbctl.kernel.pytree import component, replace, static
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.mechanical import (
    ARM_UNITS,
    MechanicalPlant,
    RigidBodyModel,
    joint_vector,
    solve_inertia,
)

LINKS = ("point", "rod")
# parameter name prefix -> the model field holding one value per link, in parameter order
PARAMETER_FIELDS = {"m": "masses", "fv": "fv", "fc": "fc"}


def to_joints(x, axis=0):
    """``T^T x`` along ``axis`` (a generalized force in the absolute angles to the joints'; on
    both axes of a matrix ``A``, ``T^T A T``): the sums from each index to the last."""
    return jnp.flip(jnp.cumsum(jnp.flip(x, axis), axis), axis)


@component
class NLinkModel(RigidBodyModel):
    """Rigid-body terms of the n-link arm for one set of parameters (true or estimated)."""

    units = ARM_UNITS

    masses: jnp.ndarray
    lengths: jnp.ndarray
    g: jnp.ndarray
    fv: jnp.ndarray
    fc: jnp.ndarray
    n_joints: int = static(2)
    links: str = static("point")

    # -- the definition: kinematics and inertias ---------------------------------------------

    @property
    def mass_offsets(self):
        """``c_k``: where link ``k``'s mass sits along it."""
        return self.lengths if self.links == "point" else self.lengths / 2

    @property
    def rotational_inertias(self):
        """``I_k`` about the mass point (0 for point masses)."""
        if self.links == "point":
            return jnp.zeros_like(self.masses)
        return self.masses * self.lengths**2 / 12

    @property
    def lever(self):
        """``L``: ``p_k = sum_s L[k, s] u(phi_s)``."""
        below = jnp.asarray(np.tril(np.ones((self.n_joints,) * 2), -1))
        return below * self.lengths[None, :] + jnp.diag(self.mass_offsets)

    def absolute_angles(self, q):
        return jnp.cumsum(q)

    def mass_points(self, q):
        """Positions of the link masses in the plane, shape ``(n, 2)``."""
        phi = self.absolute_angles(q)
        return self.lever @ jnp.stack([jnp.cos(phi), jnp.sin(phi)], axis=1)

    def joint_positions(self, q):
        """Base, every joint and the tip in the plane, shape ``(n + 1, 2)``, for drawing."""
        phi = self.absolute_angles(q)
        segments = self.lengths[:, None] * jnp.stack([jnp.cos(phi), jnp.sin(phi)], axis=1)
        return jnp.concatenate([jnp.zeros((1, 2)), jnp.cumsum(segments, axis=0)])

    # -- the terms in closed form --------------------------------------------------------------

    @property
    def coupling(self):
        """``C = L^T diag(m) L``."""
        L = self.lever
        return jnp.sum(L[:, :, None] * self.masses[:, None, None] * L[:, None, :], axis=0)

    def M(self, q):
        phi = self.absolute_angles(q)
        M_phi = self.coupling * jnp.cos(phi[:, None] - phi[None, :])
        return to_joints(to_joints(M_phi + jnp.diag(self.rotational_inertias), 0), 1)

    def Vm(self, q, qdot):
        phi, phi_dot = self.absolute_angles(q), self.absolute_angles(qdot)
        Vm_phi = self.coupling * jnp.sin(phi[:, None] - phi[None, :]) * phi_dot[None, :]
        return to_joints(to_joints(Vm_phi, 0), 1)

    def coriolis(self, q, qdot):
        """``Vm qdot`` without forming ``Vm``: ``T^T (C sin D) phi'^2``."""
        phi, phi_dot = self.absolute_angles(q), self.absolute_angles(qdot)
        return to_joints(mv(self.coupling * jnp.sin(phi[:, None] - phi[None, :]), phi_dot**2))

    def G(self, q):
        phi = self.absolute_angles(q)
        gravity_levers = jnp.sum(self.lever * self.masses[:, None], axis=0)  # L^T m
        return to_joints(self.g * gravity_levers * jnp.cos(phi))

    def F(self, qdot):
        return self.fv * qdot + self.fc * jnp.sign(qdot)

    def potential_energy(self, q):
        return self.g * self.masses @ self.mass_points(q)[:, 1]

    def forward_dynamics(self, q, qdot, tau):
        """``qddot = M^{-1} (tau - Vm qdot - G - F)``, the Coriolis vector without ``Vm``, the
        solve unrolled (:func:`~nnfbctl.kernel.linalg.spd_solve`; ``twolink``'s closed form for two
        links)."""
        rhs = tau - self.coriolis(q, qdot) - self.G(q) - self.F(qdot)
        if self.n_joints <= 2:
            return solve_inertia(self.M(q), rhs)
        return spd_solve(self.M(q), rhs)

    # -- parameters and the regressor ------------------------------------------------------------

    @property
    def mass_parameters(self):
        return tuple(f"m{i + 1}" for i in range(self.n_joints))

    @property
    def payload_parameter(self):
        return f"m{self.n_joints}"

    def parameter_names(self, friction=False):
        prefixes = tuple(PARAMETER_FIELDS) if friction else ("m",)
        return tuple(f"{p}{i + 1}" for p in prefixes for i in range(self.n_joints))

    def parameter_vector(self, friction=False):
        fields = tuple(PARAMETER_FIELDS.values()) if friction else ("masses",)
        return jnp.concatenate([getattr(self, field) for field in fields])

    def parameter_values(self, names):
        values = dict(zip(self.parameter_names(True), self.parameter_vector(True)))
        return [values[name] for name in names]

    def with_parameters(self, names, values):
        current = dict(zip(self.parameter_names(True), self.parameter_vector(True)))
        for name, value in zip(names, values):
            if name not in current:
                raise KeyError(name)
            current[name] = jnp.asarray(value, float)
        n = self.n_joints
        return replace(self, **{field: jnp.stack([current[f"{prefix}{i + 1}"] for i in range(n)])
                                for prefix, field in PARAMETER_FIELDS.items()})

    def regressor(self, q, qdot, zeta1, zeta2, friction=False):
        """``Y = d f / d theta`` for ``f = M zeta1 + Vm zeta2 + G + F``, exact since ``f`` is
        linear in ``theta`` (the masses, and ``[fv_i, fc_i]`` when friction is estimated)."""
        names = self.parameter_names(friction)

        def f(theta):
            return self.with_parameters(names, theta).lewis_f(q, qdot, zeta1, zeta2)

        return jax.jacfwd(f)(self.parameter_vector(friction))

    def known_terms(self, q, qdot, zeta1, zeta2):
        return jnp.zeros(self.n_joints)


def lagrangian_terms(model, q, qdot):
    """``(M, Vm, G)`` of ``model`` by automatic differentiation of its kinematics: the
    Jacobians ``J_k`` of :meth:`NLinkModel.mass_points` and of the absolute angles give
    ``M = sum_k m_k J_k^T J_k + I_k a_k^T a_k``, the Christoffel symbols of ``dM/dq`` give
    ``Vm``, the gradient of the potential ``G``. A check on the closed form (too slow for the
    right-hand side: Jacobians of Jacobians)."""

    def inertia(q):
        J = jax.jacfwd(model.mass_points)(q)  # (n, 2, n)
        a = jax.jacfwd(model.absolute_angles)(q)  # (n, n)
        translational = jnp.einsum("k,kdi,kdj->ij", model.masses, J, J)
        return translational + jnp.einsum("k,ki,kj->ij", model.rotational_inertias, a, a)

    dM = jax.jacfwd(inertia)(q)  # dM[k, j, i] = d M_kj / d q_i
    christoffel = 0.5 * (dM + jnp.swapaxes(dM, 1, 2) - jnp.transpose(dM, (2, 1, 0)))
    Vm = jnp.einsum("kji,i->kj", christoffel, qdot)
    return inertia(q), Vm, jax.grad(model.potential_energy)(q)


class NLinkArm:
    """``plant=nlink``: the n-link arm as a :class:`MechanicalPlant`."""

    @factory("plant")
    @staticmethod
    def create(n: int = 2, links: str = "point", masses=1.0, lengths=1.0, g: float = 9.8,
               q0=0.0, qdot0=0.0, friction_viscous=0.0, friction_coulomb=0.0):
        require_integer("n", n, 1)
        if links not in LINKS:
            raise ConfigError("links", f"must be one of {list(LINKS)}, got {links!r}")
        given = {"masses": masses, "lengths": lengths, "friction_viscous": friction_viscous,
                 "friction_coulomb": friction_coulomb}
        per_link = {key: joint_vector(value, n, key) for key, value in given.items()}
        for key in ("masses", "lengths"):
            require_positive(key, given[key])
        for key in ("friction_viscous", "friction_coulomb"):
            require_nonnegative(key, given[key])
        require_nonnegative("g", g)
        model = NLinkModel(per_link["masses"], per_link["lengths"], jnp.asarray(g, float),
                           per_link["friction_viscous"], per_link["friction_coulomb"],
                           n_joints=n, links=links)
        return MechanicalPlant.create(model, q0, qdot0)
