"""``actuator=none``: the plant receives the command as it is."""

from nnfbctl.kernel.protocols import Actuator
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory


@component
class Ideal(Actuator):
    ideal = True

    @factory("actuator")
    @classmethod
    def create(cls):
        return cls()

    def apply(self, t, v, s):
        return v, s
