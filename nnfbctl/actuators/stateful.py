"""Actuators whose output is their state (a backlash's output torque): the output can then be
measured, and :class:`~nnfbctl.actuators.actuated.ActuatedPlant` offers it to the controller as
the output ``actuator_out`` (the torque sensor a backlash compensator reads)."""

from abc import abstractmethod

from nnfbctl.kernel.protocols import Actuator


class StatefulActuator(Actuator):
    @abstractmethod
    def output(self, s):
        """The actuator's output (what ``apply`` returns as ``u``) from its state alone."""
