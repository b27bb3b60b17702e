"""Q-learning for discrete-time LQR: policy iteration on a quadratic Q-function learned from
data, without the model (001, "AD Heuristic dynamic programming (Watkins Q Learning)"; Bradtke,
Ydstie and Barto 1994; Lewis and Vrabie 2009).

The Q-function of the policy ``u = -K x`` is quadratic in ``z = [x; u]``, ``Q_K(x, u) =
z^T H z``, and satisfies the Bellman equation ``Q_K(x_k, u_k) = x_k^T Q x_k + u_k^T R u_k +
Q_K(x_{k+1}, -K x_{k+1})`` for any input ``u_k``. Each iteration:

1. *data*: ``samples`` states ``x_k ~ N(0, I)``, inputs ``u_k = -K_i x_k + e_k`` with the
   exploration noise ``e_k ~ N(0, exploration_noise^2 I)`` (seeded by ``seed``), and the next
   states ``x_{k+1}`` from the plant's map, called as a black box;
2. *policy evaluation*: ``H_i`` by batch least squares on
   ``(phi(z_k) - phi(z_{k+1}))^T vech(H) = x_k^T Q x_k + u_k^T R u_k`` with
   ``z_{k+1} = [x_{k+1}; -K_i x_{k+1}]`` and ``phi`` the quadratic basis;
3. *policy improvement*: ``K_{i+1} = H_uu^-1 H_ux`` (the ``u`` minimizing ``z^T H_i z``).

Without exploration noise ``u_k = -K_i x_k`` and the data cannot separate the ``u``-terms of
``H`` (Bradtke et al.'s persistent excitation); with exact data ``H_i`` is the Q-function of
``K_i`` and the iteration is Howard's (Hewer's), converging to the DARE solution. Where
Bradtke et al. estimate ``H`` by recursive least squares along one trajectory, this takes the
batch over one-step transitions from sampled states. ``K_0`` must stabilize the plant; the
data tell when it does not: the learned value ``x^T P x = Q_K(x, -K x)`` is then not positive
semidefinite. The plant's ``(A, B)`` are read only to log the DARE ``residual`` of each
``P_i``; ``bellman_residual`` is the RMS of the least-squares fit. Stops when
``||P_i - P_{i-1}|| <= tol``.
"""

from dataclasses import dataclass

import numpy as np

from nnfbctl.design.linear_quadratic import (
    dare_residual,
    discrete_policy_iteration,
    fit_quadratic_form,
    initial_gain,
    is_positive_semidefinite,
    linear_model,
    lq_settings,
    plant_map,
    policy_value,
    quadratic_features,
    rowwise_quadratic,
    state_feedback_design,
    unknowns,
)
from nnfbctl.design.method import DesignFailed, DesignMethod
from nnfbctl.kernel.errors import MAX_SIZE, require_integer, require_nonnegative, require_seed
from nnfbctl.kernel.registry import factory


@dataclass(frozen=True)
class QLearning(DesignMethod):
    Q: np.ndarray
    R: np.ndarray
    K0: np.ndarray
    x0: np.ndarray
    exploration_noise: float
    samples: int
    seed: int
    tol: float
    max_iterations: int

    @factory("method")
    @classmethod
    def create(cls, plant, Q=1.0, R=1.0, K0=None, exploration_noise: float = 1.0,
               samples: int | None = None, seed: int = 0, tol: float = 1e-10,
               max_iterations: int = 50):
        """``K0``: the initial stabilizing gain (``m x n``; null: zero, which needs ``A``
        stable); ``samples``: transitions per policy evaluation (null: twice the entries of
        ``H``)."""
        settings = lq_settings(plant, True, "qlearning", Q, R, tol, max_iterations)
        del settings["A"]  # the model is not used; B for the sizes only
        B = settings.pop("B")
        require_nonnegative("exploration_noise", exploration_noise)
        if samples is not None:
            require_integer("samples", samples, 1, MAX_SIZE)
        require_seed("seed", seed)
        return cls(**settings, K0=initial_gain(K0, B), exploration_noise=float(exploration_noise),
                   samples=samples or 2 * unknowns(sum(B.shape)), seed=seed)

    def undetermined(self, rank, iteration):
        """Why the data of an iteration do not determine ``H``, under the setting to change."""
        m, n = self.K0.shape
        needed = unknowns(n + m)
        fit = f"least squares of rank {rank} for the {needed} entries of H"
        if self.samples < needed:
            return DesignFailed("method.samples", f"{self.samples} transitions do not determine "
                                f"the Q-function ({fit}); use at least {needed}")
        if self.exploration_noise == 0:
            return DesignFailed("method.exploration_noise", "without exploration noise u = -K x "
                                f"and the data do not determine the Q-function ({fit}); "
                                "use exploration_noise > 0")
        return self.not_stabilizing(iteration, f"its Bellman equation has no unique solution, "
                                    f"{fit}")

    def not_stabilizing(self, iteration, why):
        if iteration == 0:
            return DesignFailed("method.K0", f"K0 does not stabilize the plant: {why}; "
                                "Q-learning must start from a stabilizing gain")
        return DesignFailed("method.samples", f"the policy of iteration {iteration} does not "
                            f"stabilize the plant: {why}; the data were too few or too noisy")

    def design(self, plant, log):
        A, B = linear_model(plant, discrete=True, method="qlearning")  # for the residual only
        m, n = self.K0.shape
        Q, R, noise = self.Q, self.R, self.exploration_noise
        next_states = plant_map(plant)
        rng = np.random.default_rng(self.seed)

        def evaluate(K):
            X = rng.standard_normal((self.samples, n))
            U = -X @ K.T + noise * rng.standard_normal((self.samples, m))
            X_next = next_states(X, U)
            features = (quadratic_features(np.hstack([X, U]))
                        - quadratic_features(np.hstack([X_next, -X_next @ K.T])))
            costs = rowwise_quadratic(X, Q) + rowwise_quadratic(U, R)
            H, rank, fit = fit_quadratic_form(features, costs, n + m)
            if rank < unknowns(n + m):
                raise self.undetermined(rank, len(log))
            P = policy_value(H, K)
            if not is_positive_semidefinite(P):
                raise self.not_stabilizing(len(log), "the learned value x^T P x of its policy "
                                           "is not positive semidefinite (smallest "
                                           f"eigenvalue {np.linalg.eigvalsh(P).min():.4g})")
            if np.linalg.eigvalsh(H[n:, n:]).min() <= 0:
                raise DesignFailed("method.samples", f"the Q-function learned at iteration "
                                   f"{len(log)} is not convex in u (H_uu not positive "
                                   "definite): the data were too few or too noisy")
            return P, H, {"bellman_residual": fit}

        K, P, converged = discrete_policy_iteration(
            log, evaluate, self.K0, self.x0, lambda P: dare_residual(A, B, Q, R, P), self.tol,
            self.max_iterations)
        return state_feedback_design(A, B, Q, R, K, P, self.x0, converged)
