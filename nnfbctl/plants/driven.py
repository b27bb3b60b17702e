"""What the arms with drive dynamics share (CATALOG 1.5 ``rled``, 1.7 ``flexjoint``).

Such a plant is the rigid two-link mechanics of :mod:`nnfbctl.plants.twolink` (a
:class:`~nnfbctl.plants.mechanical.MechanicalPlant` holding the world: disturbance on the link
torque, payload, sensor noise) driven through states of its own (armature currents, motor
angles). The link angles ``q`` stay the tracked output and what is drawn; the drive's states are
further outputs. Model-based controllers see the link model (``model``): on these plants they
act as if their command were the link torque, which is what the drive-aware designs improve on.

A subclass has the field ``arm``, declares its outputs with a ``NamedTuple`` ``measurement``
(``q`` and ``qdot`` first) and returns them from :meth:`DrivenArm.output_values`.
"""

import inspect
from abc import abstractmethod
from typing import ClassVar

from nnfbctl.kernel.errors import require_positive
from nnfbctl.kernel.protocols import Plant
from nnfbctl.kernel.pytree import replace
from nnfbctl.plants.mechanical import joint_vector
from nnfbctl.plants.twolink import TwoLinkArm


def with_arm_keys(function):
    """Advertise the keys of ``plant=twolink`` (those of :meth:`TwoLinkArm.create`) in the
    signature of ``function``, which passes them on with ``**arm``: a config's keys are then
    checked as those of the two-link arm are, and ``plant.m2=3`` means the same on every arm."""
    signature = inspect.signature(function)
    own = [p for p in signature.parameters.values() if p.kind is not p.VAR_KEYWORD]
    arm = [p.replace(kind=p.KEYWORD_ONLY)
           for p in inspect.signature(TwoLinkArm.create).parameters.values()]
    function.__signature__ = signature.replace(parameters=own + arm)
    return function


def positive_per_joint(key, value, n):
    """A per-joint constant that must be positive (an inductance, a stiffness, an inertia)."""
    vector = joint_vector(value, n, key)
    require_positive(key, value)
    return vector


class DrivenArm(Plant):
    measurement: ClassVar[type]
    drive_units: ClassVar[dict[str, str]] = {}  # of the drive's outputs and of the input

    @property
    def units(self):
        return {**self.arm.units, **self.drive_units}

    @property
    def drawing_unit(self):
        return self.arm.drawing_unit

    @property
    def outputs(self):
        return self.measurement._fields

    @property
    def n_joints(self):
        return self.arm.n_joints

    @property
    def world(self):
        return self.arm.world

    @property
    def model(self):
        return self.arm.model

    @property
    def payload_parameter(self):
        return self.arm.payload_parameter

    def model_at(self, t):
        return self.arm.model_at(t)

    def with_world(self, world):
        return replace(self, arm=self.arm.with_world(world))

    capabilities = frozenset({"rigid_body_model", "acceleration"})

    @abstractmethod
    def output_values(self, x):
        """The true outputs by name, in the order of ``measurement``."""

    def measure(self, t, x):
        values = self.output_values(x)
        noise = self.world.sensor_noise(t, {name: v.shape[0] for name, v in values.items()})
        if noise is not None:
            values = {name: v + noise[name] for name, v in values.items()}
        measured = self.measured_outputs
        return self.measurement(**{name: v if name in measured else None
                                   for name, v in values.items()})

    def true_measurement(self, x):
        return self.measurement(**self.output_values(x))

    def drawing(self, q):
        return self.arm.drawing(q)
