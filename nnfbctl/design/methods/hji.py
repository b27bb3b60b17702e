"""H-infinity state feedback by policy iteration on the Hamilton-Jacobi-Isaacs equation (001
"Bounded L2 Gain Problem for Constrained Input Systems", "Successive Solution - Algorithm 1";
Abu-Khalaf, Lewis and Huang 2006): for a prescribed ``gamma`` find ``u`` such that

    int ||z||^2 dt <= gamma^2 int ||d||^2 dt      ||z||^2 = Q(x) + W(u), from x(0) = 0

for the input-affine plant ``x' = f + g u + k d``, ``W(u) = u^T R u`` or, with inputs bounded
by ``u_max``, the non-quadratic ``2 int_0^u (u_max tanh^-1(v/u_max))^T R dv`` (001's quasi-norm).
``Q(x) = x^T Q x``, or with ``cost: tanh`` 001's minimum-time-like ``tanh(x^T Q x)``.

Algorithm 1, ``V = w^T sigma(x)`` on the even polynomial basis, each value equation solved for
``w`` by least squares over a mesh of states (``value_equation.solve_value_weights``):

* outer loop over the control ``u_j`` (``u_0`` stabilizing; ``d^0 = 0`` at each start);
* inner loop over the disturbance: solve
  ``grad V_j^i^T (f + g u_j + k d^i) + Q(x) + W(u_j) - gamma^2 ||d^i||^2 = 0``, then
  ``d^{i+1} = 1/(2 gamma^2) k^T grad V_j^i`` (the worst-case disturbance), until the weights
  settle (``V_j^i`` increases with ``i``);
* ``u_{j+1}`` = the greedy control of ``V_j^inf``: ``-1/2 R^-1 g^T grad V``, or
  ``-u_max tanh(R^-1 g^T grad V / (2 u_max))`` with bounded inputs (``policies.greedy_control``);
  until the weights of ``V_j^inf`` settle (``V_j^inf`` decreases with ``j``).

``u_0``: the greedy control of the value ``x^T P x`` of the plant's linearization at the origin,
with ``P`` the stabilizing solution of its game Riccati equation for ``gamma`` (``initial:
hinf``, the linear H-infinity state feedback) or of its LQR Riccati equation (``initial: lqr``).
A ``gamma`` below what the linearization admits has no such ``P``; a ``gamma`` below the L2 gain
that the current control achieves makes the disturbance iteration diverge (the value stops
being positive definite or does not settle): both are :class:`DesignFailed` under
``method.gamma``.

Logged per outer iteration: ``value`` at the reference states (the plant's ``x0`` unless
given), ``change`` of the weights, the ``residual`` (RMS over the mesh) of the last value
equation, the ``hji_residual`` of ``V_j^inf`` in the HJI itself (with its own greedy control and
worst-case disturbance), and the ``inner_iterations`` used.
"""

import math
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np
from scipy.linalg import LinAlgError, solve_continuous_are

from nnfbctl.design.basis import (
    PolynomialBasis,
    even_polynomials,
    quadratic_part,
    quadratic_weights,
)
from nnfbctl.design.linear_quadratic import check_stabilizable, is_stable, linearization, weight
from nnfbctl.design.method import Design, DesignFailed, DesignMethod, iterate, plant_error
from nnfbctl.design.policies import ValueGradient, greedy_control
from nnfbctl.design.value_equation import (
    grid_mesh,
    input_cost,
    solve_value_weights,
    value_equation_rows,
)
from nnfbctl.kernel.errors import (
    MAX_ITERATIONS,
    ConfigError,
    numeric_array,
    require_integer,
    require_positive,
    require_tolerance,
    show,
)
from nnfbctl.kernel.linalg import mv, tmv
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.input_affine import InputAffinePlant
from nnfbctl.plants.state_space import state_vector

COSTS = ("quadratic", "tanh")
INITIAL = ("hinf", "lqr")
MAX_MESH = 200_000


def worst_case_disturbance(grad_V, k, gamma):
    """``d = 1/(2 gamma^2) k(x)^T grad V`` (001: the stationary point of the Hamiltonian in
    ``d``)."""
    return tmv(k, grad_V) / (2 * gamma**2)


def game_riccati(A, B, D, Q, R, gamma):
    """The stabilizing, positive semidefinite ``P`` of
    ``A^T P + P A + Q - P B R^-1 B^T P + gamma^-2 P D D^T P = 0``, or ``None``."""
    q = D.shape[1]
    try:
        P = solve_continuous_are(A, np.hstack([B, D]), Q,
                                 np.block([[R, np.zeros((R.shape[0], q))],
                                           [np.zeros((q, R.shape[0])), -gamma**2 * np.eye(q)]]))
    except (LinAlgError, ValueError):
        return None
    P = (P + P.T) / 2
    closed = A - B @ np.linalg.solve(R, B.T @ P) + D @ D.T @ P / gamma**2
    if not (np.isfinite(P).all() and is_stable(closed, False)
            and np.linalg.eigvalsh(P).min() > -1e-9):
        return None
    return P


def smallest_linear_gamma(A, B, D, Q, R, upper):
    """The infimum of the ``gamma`` the linearization admits (bisection on
    :func:`game_riccati` below ``upper``), or ``None`` if it does not admit ``upper``."""
    if game_riccati(A, B, D, Q, R, upper) is None:
        return None
    lower = 0.0
    for _ in range(60):
        middle = (lower + upper) / 2
        lower, upper = (lower, middle) if game_riccati(A, B, D, Q, R, middle) is not None else (
            middle, upper)
    return upper


@dataclass(frozen=True)
class HJI(DesignMethod):
    gamma: float
    basis: PolynomialBasis
    mesh: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    cost: str
    initial: str
    reference_states: np.ndarray
    tol: float
    max_iterations: int
    inner_tol: float
    max_inner_iterations: int

    @factory("method")
    @classmethod
    def create(cls, plant, gamma: float = 15.0, order: int = 4, mesh_bound=0.5,
               mesh_points: int = 5, Q=1.0, R=1.0, cost: str = "quadratic",
               initial: str = "hinf", reference_states=None, tol: float = 1e-6,
               max_iterations: int = 30, inner_tol: float = 1e-6,
               max_inner_iterations: int = 100):
        """``mesh_bound``: the box ``|x_i| <= mesh_bound_i`` the value equations are solved
        on (a number or one per state), ``mesh_points`` per axis; ``reference_states``: the
        states whose value is logged (null: the plant's ``x0``)."""
        if not isinstance(plant, InputAffinePlant) or plant.discrete_time:
            raise plant_error("hji designs for a continuous-time input-affine plant "
                              f"(plant=rtac, plant=linear), got {type(plant).__name__}")
        if plant.disturbance_gain(plant.x0) is None:
            raise plant_error("hji needs the plant's disturbance input k(x) (plant=rtac, "
                              "or plant=linear with plant.D)")
        n, m = plant.n_states, plant.n_inputs
        require_positive("gamma", gamma)
        require_integer("mesh_points", mesh_points, 2)
        if mesh_points**n > MAX_MESH:
            raise ConfigError("mesh_points", f"{mesh_points}^{n} = {mesh_points**n} mesh points "
                              f"exceed {MAX_MESH}; take fewer")
        require_positive("mesh_bound", mesh_bound)
        bound = np.asarray(state_vector("mesh_bound", mesh_bound, n))
        if cost not in COSTS:
            raise ConfigError("cost", f"must be one of {list(COSTS)}, got {cost!r}")
        if initial not in INITIAL:
            raise ConfigError("initial", f"must be one of {list(INITIAL)}, got {initial!r}")
        R = weight("R", R, m, definite=True)
        if plant.input_bound is not None and not np.allclose(R, np.diag(np.diag(R))):
            raise ConfigError("R", f"must be diagonal for a plant with bounded inputs (the "
                              f"constrained-input cost in closed form), got {show(R)}")
        allowed = f"a list of states of {n} numbers"
        references = np.asarray(plant.x0)[None, :] if reference_states is None else (
            numeric_array("reference_states", reference_states, allowed=allowed))
        if references.ndim != 2 or references.shape[1] != n:
            raise ConfigError("reference_states", f"must be {allowed}, got "
                              f"{show(reference_states)}")
        for key, value in (("tol", tol), ("inner_tol", inner_tol)):
            require_tolerance(key, value)
        require_integer("max_iterations", max_iterations, 1, MAX_ITERATIONS)
        require_integer("max_inner_iterations", max_inner_iterations, 1, MAX_ITERATIONS)
        require_integer("order", order, 2)
        functions = math.comb(n + order, n)  # monomials up to the order: a bound of the basis
        if functions * mesh_points**n > MAX_MESH * 50:
            raise ConfigError("order", f"{order} gives up to {functions} basis functions on "
                              f"{mesh_points**n} mesh points, a least-squares problem beyond "
                              f"{MAX_MESH * 50:.3g} entries; take a lower order")
        basis = PolynomialBasis(even_polynomials(n, order))
        return cls(float(gamma), basis, np.asarray(grid_mesh(-bound, bound, mesh_points)),
                   weight("Q", Q, n, definite=False), R, cost, initial, references,
                   float(tol), max_iterations, float(inner_tol), max_inner_iterations)

    def state_cost(self, x):
        """``Q(x)``: ``x^T Q x`` or ``tanh(x^T Q x)``."""
        quadratic = x @ jnp.asarray(self.Q) @ x
        return quadratic if self.cost == "quadratic" else jnp.tanh(quadratic)

    def initial_weights(self, plant):
        """The weights of ``x^T P x``, ``P`` of the linearization's game (or LQR) Riccati
        equation; :class:`DesignFailed` under ``method.gamma`` when the game has none."""
        A, B, D = linearization(plant, "hji")
        check_stabilizable(A, B, discrete=False)
        if self.initial == "lqr":
            P = solve_continuous_are(A, B, self.Q, self.R)
        else:
            P = game_riccati(A, B, D, self.Q, self.R, self.gamma)
            if P is None:
                least = smallest_linear_gamma(A, B, D, self.Q, self.R, 1e3 * max(self.gamma, 1))
                admits = ("admits no gamma" if least is None
                          else f"has no stabilizing game Riccati solution below {least:.4g}")
                raise DesignFailed("method.gamma", f"gamma = {show(self.gamma)} is below what "
                                   f"the plant admits: its linearization at the origin {admits}")
        return quadratic_weights(self.basis, P)

    def design(self, plant, log):
        basis, gamma, R = self.basis, self.gamma, jnp.asarray(self.R)
        u_max = plant.input_bound

        def gradient(w, x):
            return tmv(basis.jacobian(x), w)

        def inputs(x, params):
            """``u_j`` (greedy in the weights ``w_u``) and ``d^i`` (worst case in ``w_d``)."""
            w_u, w_d = params
            u = greedy_control(gradient(w_u, x), plant.input_gain(x), R, u_max)
            return u, worst_case_disturbance(gradient(w_d, x), plant.disturbance_gain(x), gamma)

        def rate(x, params):
            u, d = inputs(x, params)
            return plant.drift(x) + mv(plant.input_gain(x), u) + mv(plant.disturbance_gain(x), d)

        def cost(x, params):
            u, d = inputs(x, params)
            return self.state_cost(x) + input_cost(u, R, u_max) - gamma**2 * d @ d

        mesh = jnp.asarray(self.mesh)
        sigma_ref = np.asarray(jax.vmap(basis)(jnp.asarray(self.reference_states)))

        def disturbance_loop(w_u, j):
            """The inner loop of outer iteration ``j``: ``V_j^inf``, its residual and the
            number of value equations solved."""
            w_d = np.zeros(basis.size)
            for i in range(1, self.max_inner_iterations + 1):
                w, residual = solve_value_weights(basis, rate, cost, mesh, (w_u, w_d))
                self.check_positive(w, j, i)
                change = np.linalg.norm(w - w_d) if i > 1 else np.inf
                w_d = w
                if change <= self.inner_tol:
                    return w, residual, i
            raise DesignFailed("method.gamma", f"the disturbance iteration of outer iteration "
                               f"{j} did not settle in {self.max_inner_iterations} value "
                               f"equations (weight change {change:.3g} > method.inner_tol): "
                               f"gamma = {show(gamma)} is likely below the L2 gain of the "
                               "current control on the mesh; raise method.gamma or shrink "
                               "method.mesh_bound (or raise method.max_inner_iterations)")

        def step(state):
            w_u, w_previous, j = state
            w, residual, inner = disturbance_loop(w_u, j)
            residual_hji = hji_residual(basis, rate, cost, mesh, w)
            change = np.inf if w_previous is None else np.linalg.norm(w - w_previous)
            values = sigma_ref @ w
            row = {"value" if len(values) == 1 else f"value_{k + 1}": v
                   for k, v in enumerate(values)}
            row.update(change=change, residual=residual, hji_residual=residual_hji,
                       inner_iterations=inner)
            return (w, w, j + 1), row

        w0 = self.initial_weights(plant)
        (w, _, _), converged = iterate(log, step, (w0, None, 0), self.tol, self.max_iterations)
        policy = ValueGradient.create(basis, w, R, u_max)
        P = quadratic_part(basis, w)
        values = sigma_ref @ w
        return Design({"weights": w, "P": P, "gamma": gamma}, policy, converged,
                      {"gamma": gamma, "value": float(values[0]),
                       "hji_residual": float(log.last("hji_residual")),
                       "min_eig_P": float(np.linalg.eigvalsh(P).min())})

    def check_positive(self, w, j, i):
        """The value must stay positive (semi)definite (its quadratic part ``P >= 0``): a
        ``gamma`` below the control's L2 gain drives the disturbance iteration past
        stability."""
        eigenvalues = np.linalg.eigvalsh(quadratic_part(self.basis, w))
        smallest = eigenvalues.min()
        if not np.isfinite(w).all() or smallest < -1e-9 * max(1.0, eigenvalues.max()):
            raise DesignFailed("method.gamma", f"the value of outer iteration {j} stopped "
                               f"being positive definite at disturbance iteration {i} "
                               f"(smallest eigenvalue of its quadratic part {smallest:.3g}): "
                               f"gamma = {show(self.gamma)} is below the L2 gain of the "
                               "current control on the mesh; raise method.gamma or shrink "
                               "method.mesh_bound")


def hji_residual(basis, rate, cost, mesh, w):
    """The RMS over the mesh of the HJI for ``V = w^T sigma``: the value equation with its own
    greedy control and worst-case disturbance (``params = (w, w)``)."""
    rows, rhs = (np.asarray(a) for a in value_equation_rows(basis, rate, cost, mesh, (w, w)))
    return float(np.sqrt(np.mean((rows @ w - rhs) ** 2)))
