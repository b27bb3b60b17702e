"""Rigid-link electrically driven arm, ``plant=rled`` (CATALOG 1.5; 000 "Flexible actuators",
002 "NN Controller for Electrically Driven Robot Using Backstepping", Fig. 9):

    M(q) qddot + Vm(q, qdot) qdot + G(q) + F(qdot) + tau_d = K_T i
    L idot + R i + K_B qdot = u_e

the two-link mechanics of :mod:`nnfbctl.plants.twolink` driven by one armature-controlled DC
motor per joint: the input is the armature voltage ``u_e`` (V), the armature current ``i`` (A)
is a state and an output (logged ``i_1``, ``i_2``). ``L``, ``R``, ``K_T``, ``K_B`` are diagonal
(one value per joint); the disturbance of ``world`` acts on the link torque (``tau_d``).

Motor constants (defaults): the armature of the DC motor of the Control Tutorials for MATLAB &
Simulink (University of Michigan, "DC Motor Speed: System Modeling"; docs/sources.md),
``R = 1 Ohm``, ``L = 0.5 H``, ``K = 0.01 N m/A = 0.01 V s/rad``, seen at the joint through a
100:1 gear, which multiplies both constants by 100: ``K_T = K_B = 1``. Its rotor inertia and
friction are left out, as in the RLED model of the sources. The electrical time constant
``L / R = 0.5 s`` is slower than the arm's closed loop under the default gains (Kv = 20,
Lam = 5): a design that takes the voltage for a torque suffers from it (experiment
``rled_backstepping``).
"""

from typing import NamedTuple

import jax
import jax.numpy as jnp

from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory
from nnfbctl.plants.driven import DrivenArm, positive_per_joint, with_arm_keys
from nnfbctl.plants.mechanical import MechanicalPlant, joint_vector
from nnfbctl.plants.twolink import TwoLinkArm


class ElectricMeasurement(NamedTuple):
    q: jax.Array
    qdot: jax.Array
    i: jax.Array


@component
class ElectricArm(DrivenArm):
    """State ``x = [q, qdot, i]``, input ``u_e``, outputs ``q``, ``qdot``, ``i``."""

    arm: MechanicalPlant
    L: jnp.ndarray
    R: jnp.ndarray
    K_T: jnp.ndarray
    K_B: jnp.ndarray
    i0: jnp.ndarray

    measurement = ElectricMeasurement
    input_name = "u_e"
    drive_units = {"i": "A", "u_e": "V"}

    @property
    def state_names(self):
        return self.arm.state_names + tuple(f"i_{j + 1}" for j in range(self.n_joints))

    def initial_state(self):
        return jnp.concatenate([self.arm.initial_state(), self.i0])

    def output_values(self, x):
        n = self.n_joints
        return {"q": x[:n], "qdot": x[n:2 * n], "i": x[2 * n:]}

    def dynamics(self, t, x, u_e):
        n = self.n_joints
        mechanics, i = x[:2 * n], x[2 * n:]
        i_dot = (u_e - self.R * i - self.K_B * mechanics[n:]) / self.L
        return jnp.concatenate([self.arm.dynamics(t, mechanics, self.K_T * i), i_dot])

    def acceleration(self, x_dot):
        n = self.n_joints
        return x_dot[n:2 * n]


class RLED:
    """``plant=rled``: the two-link arm (every key of ``plant=twolink``) with armature circuits."""

    @factory("plant")
    @staticmethod
    @with_arm_keys
    def create(L=0.5, R=1.0, K_T=1.0, K_B=1.0, i0=(0.0, 0.0), **arm):
        """``L`` (H), ``R`` (Ohm), ``K_T`` (N m/A), ``K_B`` (V s/rad): a number for every
        joint or one per joint, each > 0; ``i0`` the initial currents (A)."""
        arm = TwoLinkArm.create(**arm)
        n = arm.n_joints
        constants = {key: positive_per_joint(key, value, n)
                     for key, value in (("L", L), ("R", R), ("K_T", K_T), ("K_B", K_B))}
        return ElectricArm(arm, **constants, i0=joint_vector(i0, n, "i0"))
