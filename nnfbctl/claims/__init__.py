"""The sources' claims as data.

Each function here runs what one claim is checked on (an experiment file of ``experiments/``,
or the components a claim names) and returns its trajectories. A claim is declared once
(:mod:`nnfbctl.claims.declared`: what it runs, its quantities, thresholds and their origin, its
figure) in a module of this package; ``tests/test_claims.py`` evaluates every declaration on
these trajectories, the README's table is written from them (:mod:`nnfbctl.claims.table`) and
``make figures`` (:mod:`nnfbctl.gallery`) draws the same runs, so each figure in
``docs/figures/`` shows exactly the data its claim checks. Results are cached per process
(several claims and figures share a run): treat them as read-only.
"""

from functools import cache

import jax.numpy as jnp
import numpy as np

from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.engine.simulate import simulate
from nnfbctl.record.diagnostics import add_pe_level
from nnfbctl.runner import run_simulation

I2 = jnp.eye(2)


def compose_experiment(name, *overrides):
    return compose([*([f"experiment={name}"] if name else []), *overrides])


def run_experiment_file(name, *overrides):
    """``(setup, trajectory)`` of ``nnfb run experiment=NAME OVERRIDES``, in-process (``name``
    ``None``: the defaults with the overrides); the trajectory carries the PE level as the run
    folder's does."""
    setup = build(compose_experiment(name, *overrides))
    traj = run_simulation(setup)
    add_pe_level(traj, setup.record["pe_window"])
    return setup, traj


experiment = cache(run_experiment_file)


@cache
def nn_vs_pd():
    """002 Table 1 / 000 Theorem 1: PD and the Lewis NN controller with the same Kv = 20,
    Lam = 5 on the two-link arm and Lewis's reference, T = 20 s."""
    from nnfbctl.controllers.classical.pd import PD
    from nnfbctl.controllers.nn.lewis_nn import LewisNN
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.sinusoid import Sinusoid

    plant, reference = TwoLinkArm.create(), Sinusoid.lewis()
    return {name: simulate(plant, controller, reference, t_final=20.0) for name, controller in (
        ("pd", PD.create(20 * I2, 5 * I2)), ("nn", LewisNN.create(20 * I2, 5 * I2)))}


@cache
def nn_weights():
    """The Lewis NN controller of :func:`nn_vs_pd` over 60 s (weight norms plateau)."""
    from nnfbctl.controllers.nn.lewis_nn import LewisNN
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.sinusoid import Sinusoid

    return simulate(TwoLinkArm.create(), LewisNN.create(20 * I2, 5 * I2), Sinusoid.lewis(),
                    t_final=60.0)


@cache
def ct_exact():
    """Computed torque with the true model, Kp = 100, Kv = 20, qd = sin t, 6 s."""
    from nnfbctl.controllers.classical.computed_torque import ComputedTorque
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.sinusoid import Sinusoid

    plant = TwoLinkArm.create()
    return simulate(plant, ComputedTorque.exact(plant, 100 * I2, 20 * I2, 5 * I2),
                    Sinusoid.create(), t_final=6.0)


@cache
def pd_integral():
    """PD and PID (Ki = 50) holding the set-point (0.5, -0.3) against gravity, 20 s."""
    from nnfbctl.controllers.classical.pd import PD
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.setpoint import SetPoint

    plant, reference = TwoLinkArm.create(), SetPoint.create((0.5, -0.3))
    return {name: simulate(plant, controller, reference, t_final=20.0) for name, controller in (
        ("pd", PD.create(20 * I2, 5 * I2)), ("pid", PD.create(20 * I2, 5 * I2, Ki=50.0)))}


FEEDBACK_LINEARIZATION_KV = 4.0


@cache
def feedback_linearization():
    """000: feedback linearization of ``linear2`` with the known f, Kv = 4, Lam = 2, 2 s."""
    from nnfbctl.controllers.classical.feedback_linearization import FeedbackLinearization
    from nnfbctl.plants.linear2 import Linear2
    from nnfbctl.references.sinusoid import Sinusoid

    plant = Linear2.create(y0=0.3, ydot0=-0.2)
    eye = jnp.eye(1)
    controller = FeedbackLinearization.create(plant, FEEDBACK_LINEARIZATION_KV * eye, 2.0 * eye)
    return simulate(plant, controller, Sinusoid.create(n_joints=1), t_final=2.0)


def modeling_error_vs_adaptive():
    """003 Fig. 5: the experiment ``modeling_error_vs_adaptive`` for each of its two
    controllers, ``{controller: (setup, trajectory)}``."""
    return {controller: experiment("modeling_error_vs_adaptive", f"controller={controller}")
            for controller in ("modeling_error", "slotine_li")}


FRICTION = ("plant.friction_coulomb=[1.0,1.0]", "reference=sin", "sim.t_final=15")


def adaptive_robust_friction():
    """000 "adaptive plus robust": unmodelled Coulomb friction, the adaptive law alone and with
    the robust term (bound F = 3, eps = 0.02); ``{name: (setup, trajectory)}``."""
    return {
        "adaptive_lip": experiment(None, "controller=adaptive_lip", *FRICTION),
        "adaptive_robust": experiment(None, "controller=adaptive_robust",
                                      "controller.bound=[3,0,0]", "controller.eps=0.02",
                                      *FRICTION),
    }


def nn_friction():
    """000 "Friction Compensation": the experiment ``nn_friction`` for the NN and the PD
    controller, ``{controller: (setup, trajectory)}``."""
    return {controller: experiment("nn_friction", f"controller={controller}")
            for controller in ("nn", "pd")}
def nn_family():
    """The NN family (issue 11) on one task: ``experiment=nn_family``, each controller of its
    sweep run alone, ``{controller: (setup, trajectory)}`` in the sweep's order."""
    import yaml

    from nnfbctl.paths import EXPERIMENTS_DIR

    text = (EXPERIMENTS_DIR / "nn_family.yaml").read_text()
    controllers = yaml.safe_load(text)["hydra"]["sweeper"]["params"]["controller"].split(",")
    return {name: experiment("nn_family", f"controller={name}") for name in controllers}


# the linear-quadratic designs of 001 (issue 12), each from a stabilizing start where it needs one
LQ_DESIGNS = {
    "kleinman": ("plant=linear", "plant.A=[[0,1],[2,-1]]", "method.K0=[[4,4]]"),
    "howard": ("plant=linear_discrete", "method.K0=[[2,2]]"),
    "hdp": ("plant=linear_discrete",),
    "qlearning": ("plant=linear_discrete", "method.K0=[[2,2]]"),
}


@cache
def lq_designs():
    """``{method: (rows, optimal cost)}``: each linear-quadratic design's iterations and the
    optimal value ``x0^T P x0`` with ``P`` from scipy's CARE (continuous) or DARE (discrete)."""
    from scipy.linalg import solve_continuous_are, solve_discrete_are

    from nnfbctl.design.app import compute_design

    out = {}
    for method, overrides in LQ_DESIGNS.items():
        plant, _, rows = compute_design(f"method={method}", *overrides)
        A, B, x0 = (np.asarray(v) for v in (plant.A, plant.B, plant.x0))
        Q, R = np.eye(A.shape[0]), np.eye(B.shape[1])  # the methods' default weights
        solve = solve_discrete_are if plant.discrete_time else solve_continuous_are
        out[method] = rows, float(x0 @ solve(A, B, Q, R) @ x0)
    return out
def nn_discrete_narendra():
    """002 Table 3 on a discrete-time plant (Jagannathan and Lewis 1996): the experiment
    ``nn_discrete_narendra`` with the learning on and off (``controller.a1=0``),
    ``{name: (setup, trajectory)}``."""
    return {"learning": experiment("nn_discrete_narendra"),
            "learning off (a1 = 0)": experiment("nn_discrete_narendra", "controller.a1=0")}
