"""Boundary-layer robust controller (000 "Robust Control"; CATALOG 3.3).

    tau = f_hat(x) + Kv r - v_r,
    v_r = -r F(x) / ||r||  if ||r|| >= eps,   -r F(x) / eps  otherwise

``f_hat = M0 zeta1 + Vm0 zeta2 + G0 + F0`` from a nominal model (the plant's structure with the
parameters of ``nominal``, e.g. 000's assumed ``(a1, a2) = (4, 2)`` for the actual ``(3, 5)``), and
a known bound ``||f - f_hat|| <= F(x) = rho0 + rho1 ||x|| + rho2 ||x||^2 + rho_zeta ||zeta1||`` with
``x = [q, qdot]``. A non-dynamic controller: the error does not vanish but stays in a band of
size about ``eps``.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import (
    NO_STATE,
    FilteredErrorController,
    filtered_errors,
    nominal_model,
)
from nnfbctl.kernel.errors import (
    ConfigError,
    numeric_array,
    require_nonnegative,
    require_positive,
    show,
)
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory


@component
class BoundingFunction:
    """``F(x) = rho0 + rho1 ||x|| + rho2 ||x||^2 + rho_zeta ||zeta1||``, ``x = [q, qdot]``."""

    rho: jnp.ndarray
    rho_zeta: jnp.ndarray

    @classmethod
    def create(cls, rho, rho_zeta=0.0):
        allowed = "a list [rho0, rho1, rho2]"
        rho = numeric_array("bound", rho, allowed=allowed)
        if rho.shape != (3,):
            raise ConfigError("bound", f"must be {allowed}, got {show(rho)}")
        require_nonnegative("bound", rho)
        require_nonnegative("bound_zeta", rho_zeta)
        return cls(jnp.asarray(rho), jnp.asarray(rho_zeta, float))

    def __call__(self, meas, err):
        x = jnp.sqrt(meas.q @ meas.q + meas.qdot @ meas.qdot)
        return (self.rho[0] + self.rho[1] * x + self.rho[2] * x**2
                + self.rho_zeta * jnp.linalg.norm(err.zeta1))


def boundary_layer_term(r, F, eps):
    """``v_r``: ``-r F / max(||r||, eps)`` (the two cases of 000 in one expression)."""
    return -r * F / jnp.maximum(jnp.linalg.norm(r), eps)


@component
class Robust(FilteredErrorController):
    model: object
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    bound: BoundingFunction
    eps: jnp.ndarray

    requires = frozenset({"rigid_body_model"})

    @factory("controller")
    @classmethod
    def create(cls, plant, Kv, Lam, nominal=None, bound=(0.0, 3.2, 0.0),
               bound_zeta: float = 0.0, eps: float = 0.05):
        require_positive("eps", eps)
        return cls(nominal_model(plant.model, nominal), Kv, Lam,
                   BoundingFunction.create(bound, bound_zeta), jnp.asarray(eps, float))

    def initial_state(self):
        return NO_STATE

    def control(self, t, meas, ref, z):
        err = filtered_errors(meas, ref, self.Lam)
        f_hat = self.model.lewis_f(meas.q, meas.qdot, err.zeta1, err.zeta2)
        F = self.bound(meas, err)
        v_r = boundary_layer_term(err.r, F, self.eps)
        tau = f_hat + mv(self.Kv, err.r) - v_r
        return tau, NO_STATE, {"bound_F": F, "r_norm": jnp.linalg.norm(err.r)}

    def diagnostics(self, plant, t, meas, ref, z):
        """``L = r^T M r / 2`` (000's ``L = r^T r / 2`` for unit inertia)."""
        err = filtered_errors(meas, ref, self.Lam)
        return {"lyapunov": 0.5 * err.r @ plant.model_at(t).M(meas.q) @ err.r}
