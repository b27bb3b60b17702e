"""The maximum-radius orbit transfer by Pontryagin's principle and single shooting (001's rocket
orbit injection, ``plant=rocket``; the problem and its numbers are those of Bryson and Ho,
*Applied Optimal Control*, 1975, pp. 66-69, after Moyer and Pinkham 1964; 001 states the
dynamics and the objectives "minimum time" and "minimum fuel" without a solution).

Find the thrust-angle program ``phi(t)`` that takes the rocket, thrusting at constant ``F``
from its initial state, to the largest circular orbit in the time ``t_f``: maximize
``r(t_f)`` subject to ``psi = (w(t_f), v(t_f) - sqrt(mu / r(t_f))) = 0``. With the mass
``m(t) = m0 - mdot t`` known, the state is ``(r, w, v)`` and the Hamiltonian (costates
``lam = (lam_r, lam_w, lam_v)``)::

    H = lam_r w + lam_w (v^2/r - mu/r^2 + (F/m) sin phi) + lam_v (-w v/r + (F/m) cos phi)

is maximized by the steering law ``sin phi = lam_w / rho``, ``cos phi = lam_v / rho``
(``rho = sqrt(lam_w^2 + lam_v^2)``; ``tan phi = lam_w / lam_v``), and ``lam' = -dH/dx``::

    lam_r' = lam_w (v^2/r^2 - 2 mu/r^3) - lam_v w v / r^2
    lam_w' = -lam_r + lam_v v / r
    lam_v' = -2 lam_w v / r + lam_v w / r

At ``t_f``, ``lam = d(r + nu^T psi)/dx`` for some multipliers ``nu``; eliminating them leaves
the transversality condition ``lam_r(t_f) = 1 + lam_v(t_f) sqrt(mu) / (2 r(t_f)^(3/2))``. The
three unknown initial costates are found by Newton's method on the three terminal conditions
(``w``, ``v - sqrt(mu/r)`` and the transversality residual at ``t_f``), with their Jacobian by
``jax.jacfwd`` through the fixed-step RK4 integration of state and costate over ``steps``
steps; a step is halved until the residual's norm decreases (damped Newton). Each iteration
logs the ``residual`` (the norm of the terminal conditions after the step), the ``change`` of
the costates, the ``step`` fraction taken and ``r_final``. The iteration stops when the change
is at most ``tol``; a singular Jacobian, a trajectory leaving the domain (``r`` through 0), a
step that cannot reduce the residual or no convergence in ``max_iterations`` stop the design
(``DesignFailed``).

The design holds the program ``phi(t)`` on the grid (a ``time_program`` that
``controller=designed`` plays back, interpolated linearly), the state and costates along it;
its summary the final radius and terminal errors. With Bryson and Ho's numbers (the plant's
defaults, ``t_f = 3.32``) the optimal final radius is ``r(t_f) = 1.525`` (their value, to the
three decimals they give).
"""

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from nnfbctl.design.method import Design, DesignFailed, DesignMethod, iterate, plant_error
from nnfbctl.design.policies import TimeProgram
from nnfbctl.engine.integrators import rk4_step
from nnfbctl.kernel.errors import (
    MAX_ITERATIONS,
    MAX_SIZE,
    ConfigError,
    require_integer,
    require_positive,
    require_tolerance,
    show,
)
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.rocket import Rocket
from nnfbctl.plants.state_space import state_vector

SINGULAR = 1e12  # the condition number above which the Jacobian counts as singular
MIN_STEP = 2.0**-10  # the smallest step fraction tried
RESIDUAL_TOL = 1e-9  # what a converged shooting must meet (the norm of the terminal conditions)


def steering(lam):
    """The thrust angle maximizing ``H``: ``phi = atan2(lam_w, lam_v)``."""
    return jnp.arctan2(lam[1], lam[2])


def costate_rate(mu, x, lam):
    """``lam' = -dH/dx`` over ``x = (r, w, v)``."""
    r, w, v = x[0], x[1], x[2]
    lam_r, lam_w, lam_v = lam[0], lam[1], lam[2]
    return jnp.stack([lam_w * (v**2 / r**2 - 2 * mu / r**3) - lam_v * w * v / r**2,
                      -lam_r + lam_v * v / r,
                      -2 * lam_w * v / r + lam_v * w / r])


def terminal_conditions(mu, x, lam):
    """``w``, ``v - sqrt(mu / r)`` and the transversality residual at ``t_f``."""
    r, w, v = x[0], x[1], x[2]
    return jnp.stack([w, v - jnp.sqrt(mu / r),
                      lam[0] - 1 - lam[2] * jnp.sqrt(mu) / (2 * r**1.5)])


@dataclass(frozen=True)
class OrbitTransfer(DesignMethod):
    t_final: float
    steps: int
    costate0: np.ndarray
    tol: float
    max_iterations: int

    @factory("method")
    @classmethod
    def create(cls, plant, t_final: float = 3.32, steps: int = 1000,
               costate0=(1.0, 0.5, 1.0), tol: float = 1e-12, max_iterations: int = 30):
        """``costate0``: the first guess of ``(lam_r, lam_w, lam_v)`` at ``t = 0``."""
        if not isinstance(plant, Rocket):
            raise plant_error(f"orbit_transfer designs for plant=rocket, got "
                              f"{type(plant).__name__}")
        if float(plant.F) <= 0:
            raise plant_error("orbit_transfer needs thrust to steer (plant.F > 0), got F = 0")
        require_positive("t_final", t_final)
        plant.check_horizon(t_final, key="t_final")
        require_integer("steps", steps, 10, MAX_SIZE)
        guess = np.asarray(state_vector("costate0", costate0, 3,
                                        allowed="a list of 3 numbers (lam_r, lam_w, lam_v)"))
        if not np.any(guess[1:]):
            raise ConfigError("costate0", "lam_w and lam_v must not both be 0 (they give the "
                              f"thrust direction), got {show(list(costate0))}")
        require_tolerance("tol", tol)
        require_integer("max_iterations", max_iterations, 1, MAX_ITERATIONS)
        return cls(float(t_final), steps, guess, float(tol), max_iterations)

    def integrator(self, plant):
        """``lam(0) -> (x, lam)`` along the grid (``steps + 1`` rows each), the mass included
        in ``x``, by RK4 on the plant's own rate and :func:`costate_rate`."""
        mu, h = plant.mu, self.t_final / self.steps

        def rate(t, y):
            x, lam = y[:4], y[4:]
            phi = steering(lam)
            return jnp.concatenate([plant.rate(t, x, phi[None]), costate_rate(mu, x, lam)])

        def step(y, k):
            return rk4_step(rate, k * h, y, h), y

        def trajectory(lam0):
            y0 = jnp.concatenate([plant.x0, lam0])
            last, ys = jax.lax.scan(step, y0, jnp.arange(self.steps))
            ys = jnp.concatenate([ys, last[None]])
            return ys[:, :4], ys[:, 4:]

        return trajectory

    def design(self, plant, log):
        trajectory = self.integrator(plant)

        def conditions(lam0):
            x, lam = trajectory(lam0)
            return terminal_conditions(plant.mu, x[-1], lam[-1])

        residual = jax.jit(conditions)
        jacobian = jax.jit(jax.jacfwd(conditions))

        def norm(lam0):
            value = float(jnp.linalg.norm(residual(lam0)))
            return value if np.isfinite(value) else np.inf

        def newton(state):
            lam0, current = state
            iteration = len(log)
            J = np.asarray(jacobian(lam0))
            if not np.all(np.isfinite(J)) or np.linalg.cond(J) > SINGULAR:
                raise DesignFailed("method.costate0", f"the Jacobian of the terminal "
                                   f"conditions is singular at iteration {iteration} "
                                   f"(costates {show(np.asarray(lam0).tolist())}); start "
                                   "from other costates")
            direction = np.linalg.solve(J, -np.asarray(residual(lam0)))
            fraction = 1.0
            while norm(lam0 + fraction * direction) >= current > RESIDUAL_TOL:
                fraction /= 2
                if fraction < MIN_STEP:
                    raise DesignFailed("method.costate0", f"no Newton step reduces the "
                                       f"terminal residual {current:.3g} at iteration "
                                       f"{iteration}; start from other costates")
            new = lam0 + fraction * direction
            new_norm = norm(new)
            x, _ = trajectory(new)
            row = {"residual": new_norm, "change": np.linalg.norm(fraction * direction),
                   "step": fraction, "r_final": x[-1, 0]}
            return (new, new_norm), row

        start = norm(jnp.asarray(self.costate0))
        if not np.isfinite(start):
            raise DesignFailed("method.costate0", "the trajectory from these costates leaves "
                               "the domain (r through 0); start from other costates")
        (lam0, final_norm), converged = iterate(
            log, newton, (jnp.asarray(self.costate0), start), self.tol, self.max_iterations)
        if not converged or final_norm > RESIDUAL_TOL:
            raise DesignFailed("method.max_iterations", f"Newton's method did not converge in "
                               f"{len(log)} iterations (terminal residual {final_norm:.3g}); "
                               "raise method.max_iterations or start from other "
                               "method.costate0")
        x, lam = (np.asarray(a) for a in trajectory(lam0))
        t = np.linspace(0.0, self.t_final, self.steps + 1)
        phi = np.unwrap(np.asarray(jax.vmap(steering)(lam)))
        r_f, w_f, v_f = x[-1, :3]
        circular_error = v_f - np.sqrt(float(plant.mu) / r_f)
        return Design(
            {"t": t, "phi": phi, "r": x[:, 0], "w": x[:, 1], "v": x[:, 2], "m": x[:, 3],
             "costates": lam, "costate0": np.asarray(lam0)},
            TimeProgram(jnp.asarray(t), jnp.asarray(phi)[:, None]), True,
            {"r_final": float(r_f), "w_final": float(w_f),
             "circular_speed_error": float(circular_error),
             "phi_initial_deg": float(np.degrees(phi[0])),
             "phi_final_deg": float(np.degrees(phi[-1])), "residual": float(final_norm)},
            run_overrides=(f"sim.t_final={self.t_final!r}",))
