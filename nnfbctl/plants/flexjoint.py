"""Flexible-joint two-link arm, ``plant=flexjoint`` (CATALOG 1.7; 000 Fig. 5.2.4(b), "Neural
network backstepping controller for Flexible-Joint robot arm"), Spong's model (Spong 1987,
docs/sources.md; the rotor's gyroscopic coupling neglected, his simplifying assumption):

    M(q) qddot + Vm(q, qdot) qdot + G(q) + F(qdot) + tau_d + K (q - theta) = 0
    J thetaddot + B thetadot - K (q - theta) = u

``q`` are the link angles (the rigid two-link mechanics of :mod:`nnfbctl.plants.twolink`,
tracked and drawn), ``theta`` the motor angles (seen at the link through the gear), coupled by a
torsional spring of stiffness ``K`` per joint; the input ``u`` is the motor torque, one per
joint. ``K``, ``J``, ``B`` are diagonal; the disturbance of ``world`` acts on the links.

Parameters (defaults): ``K = 100 N m/rad``; a motor of rotor inertia ``1e-5 kg m^2`` and
viscous damping ``5e-4 N m s/rad`` seen at the link through a 100:1 gear (both times 100^2):
``J = 0.1 kg m^2``, ``B = 5 N m s/rad``. The motor-side mode ``sqrt(K / J)`` is about 32 rad/s
and the locked-motor link modes ``sqrt(K / M)`` 3 to 6 rad/s (``M`` of the default arm from
about 3 to 10 kg m^2), at the bandwidth of the rigid designs under the default gains
(Kv = 20, Lam = 5): a controller that ignores the spring oscillates (experiment
``flexjoint_backstepping``). Illustrative values chosen for that ratio, not a measured arm.
"""

from typing import NamedTuple

import jax
import jax.numpy as jnp

from nnfbctl.kernel.errors import require_nonnegative
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.driven import DrivenArm, positive_per_joint, with_arm_keys
from nnfbctl.plants.mechanical import MechanicalPlant, joint_vector
from nnfbctl.plants.twolink import TwoLinkArm


class FlexJointMeasurement(NamedTuple):
    q: jax.Array
    qdot: jax.Array
    motor_angle: jax.Array
    motor_velocity: jax.Array


@component
class FlexibleJointArm(DrivenArm):
    """State ``x = [q, qdot, theta, thetadot]``, input ``tau`` (at the motors), outputs ``q``,
    ``qdot``, ``motor_angle``, ``motor_velocity``."""

    drive_units = {"motor_angle": "rad", "motor_velocity": "rad/s"}

    arm: MechanicalPlant
    K: jnp.ndarray
    J: jnp.ndarray
    B: jnp.ndarray
    motor_angle0: jnp.ndarray
    motor_velocity0: jnp.ndarray

    measurement = FlexJointMeasurement

    @property
    def state_names(self):
        n = self.n_joints
        return self.arm.state_names + tuple(
            f"{name}_{j + 1}" for name in ("motor_angle", "motor_velocity") for j in range(n))

    def initial_state(self):
        return jnp.concatenate([self.arm.initial_state(), self.motor_angle0,
                                self.motor_velocity0])

    def output_values(self, x):
        n = self.n_joints
        return {"q": x[:n], "qdot": x[n:2 * n], "motor_angle": x[2 * n:3 * n],
                "motor_velocity": x[3 * n:]}

    def dynamics(self, t, x, u):
        n = self.n_joints
        links, theta, theta_dot = x[:2 * n], x[2 * n:3 * n], x[3 * n:]
        spring = self.K * (theta - links[:n])
        theta_ddot = (u - self.B * theta_dot - spring) / self.J
        return jnp.concatenate([self.arm.dynamics(t, links, spring), theta_dot, theta_ddot])

    def acceleration(self, x_dot):
        n = self.n_joints
        return x_dot[n:2 * n]


class FlexJoint:
    """``plant=flexjoint``: the two-link arm (every key of ``plant=twolink``) with a spring
    between each link and its motor."""

    @factory("plant")
    @staticmethod
    @with_arm_keys
    def create(K=100.0, J=0.1, B=5.0, motor_angle0=None, motor_velocity0=None, **arm):
        """``K`` (N m/rad) and ``J`` (kg m^2) > 0, ``B`` (N m s/rad) >= 0: a number for every
        joint or one per joint. ``motor_angle0``, ``motor_velocity0``: the motor's initial
        state, by default that of the link (the spring relaxed)."""
        arm = TwoLinkArm.create(**arm)
        n = arm.n_joints
        K, J = positive_per_joint("K", K, n), positive_per_joint("J", J, n)
        damping = joint_vector(B, n, "B")
        require_nonnegative("B", B)
        q0, qdot0 = arm.q0, arm.qdot0
        theta0 = q0 if motor_angle0 is None else joint_vector(motor_angle0, n, "motor_angle0")
        theta_dot0 = (qdot0 if motor_velocity0 is None
                      else joint_vector(motor_velocity0, n, "motor_velocity0"))
        return FlexibleJointArm(arm, K, J, damping, theta0, theta_dot0)
