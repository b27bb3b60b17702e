"""A plant driven through an actuator: the plant's state extended by the actuator's, the command
``v`` turned into the plant's input ``u`` by :meth:`Actuator.apply`, and both logged as
``actuator_in`` and ``actuator_out``. An actuator whose output is its state
(:class:`~nnfbctl.actuators.stateful.StatefulActuator`, a backlash) adds that output to the
plant's measured outputs as ``actuator_out``. Everything else is the plant's."""

from functools import cache
from typing import NamedTuple

from nnfbctl.actuators.stateful import StatefulActuator
from nnfbctl.kernel.protocols import ARBITRARY, Plant
from nnfbctl.kernel.pytree import component, replace

MEASURED_OUTPUT = "actuator_out"


@cache
def measurement_with_actuator(fields):
    """The plant's measurement record (a NamedTuple of ``fields``) with ``actuator_out``."""
    return NamedTuple("ActuatedMeasurement", [(f, object) for f in (*fields, MEASURED_OUTPUT)])


def actuator_of(plant):
    """The actuator in front of ``plant`` (``None`` for the ideal one, which leaves the plant
    unwrapped)."""
    return plant.actuator if isinstance(plant, ActuatedPlant) else None


@component
class ActuatedPlant(Plant):
    plant: Plant
    actuator: object

    @classmethod
    def create(cls, plant, actuator):
        return cls(plant, actuator)

    @property
    def measures_actuator(self):
        return isinstance(self.actuator, StatefulActuator)

    @property
    def outputs(self):
        return (*self.plant.outputs, MEASURED_OUTPUT) if self.measures_actuator else \
            self.plant.outputs

    @property
    def capabilities(self):
        """The plant's, but a contact surface: its force law is written for the bare arm."""
        return self.plant.capabilities - {"contact_surface"}

    @property
    def without_actuator(self):
        return self.plant.without_actuator

    @property
    def units(self):
        """The plant's; the actuator's command and output are in the input's unit."""
        units = self.plant.units
        unit = units.get(self.plant.input_name, ARBITRARY)
        return {**units, "actuator_in": unit, MEASURED_OUTPUT: unit}

    drawing_unit = property(lambda self: self.plant.drawing_unit)

    input_name = property(lambda self: self.plant.input_name)
    position_output = property(lambda self: self.plant.position_output)
    drawing_outputs = property(lambda self: self.plant.drawing_outputs)
    discrete_time = property(lambda self: self.plant.discrete_time)
    sample_time = property(lambda self: self.plant.sample_time)
    n_joints = property(lambda self: self.plant.n_joints)
    n_inputs = property(lambda self: self.plant.n_inputs)
    payload_parameter = property(lambda self: self.plant.payload_parameter)
    world = property(lambda self: self.plant.world)
    model = property(lambda self: self.plant.model)  # the rigid_body_model capability's

    @property
    def state_names(self):
        return self.plant.state_names

    def with_world(self, world):
        return replace(self, plant=self.plant.with_world(world))

    def initial_state(self):
        return self.plant.initial_state(), self.actuator.initial_state(self.n_inputs)

    def dynamics(self, t, x, v):
        plant_x, s = x
        u, s_dot = self.actuator.apply(t, v, s)
        return self.plant.dynamics(t, plant_x, u), s_dot

    def acceleration(self, x_dot):
        return self.plant.acceleration(x_dot[0])

    def measure(self, t, x):
        return self._with_actuator_output(self.plant.measure(t, x[0]), x[1],
                                          MEASURED_OUTPUT in self.measured_outputs)

    def true_measurement(self, x):
        return self._with_actuator_output(self.plant.true_measurement(x[0]), x[1], True)

    def _with_actuator_output(self, measurement, s, measured):
        if not self.measures_actuator:
            return measurement
        record = measurement_with_actuator(type(measurement)._fields)
        return record(*measurement, self.actuator.output(s) if measured else None)

    def logged_outputs(self, x):
        return self.plant.logged_outputs(x[0])

    def logged_inputs(self, t, x, v):
        return {"actuator_in": v, MEASURED_OUTPUT: self.actuator.apply(t, v, x[1])[0]}

    def drawing(self, q, **outputs):
        return self.plant.drawing(q, **outputs)

    def check_horizon(self, t_final):
        self.plant.check_horizon(t_final)

    def phase_planes(self):
        return self.plant.phase_planes()

    def model_at(self, t):
        return self.plant.model_at(t)
