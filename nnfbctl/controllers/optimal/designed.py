"""``controller=designed``: the controller an ``nnfb design`` folder holds
(``controller.design=FOLDER``), run in closed loop on the plant it was designed for.

The law is the design's policy (:mod:`nnfbctl.design.policies`): ``u = -K x``, ``u = -K y``,
the greedy control of the designed value function, or an open-loop program ``u(t)``. The run's
plant must be the design's (same model and parameters; its initial state may differ, and so
may the inputs a plant names ``exogenous``, such as the RTAC's disturbance force). For the
feedback laws the task is regulation to the origin, so the tracking error is ``e = 0 - x``
(``0 - y`` for output feedback); the design's value function along the run is logged as
``value`` where it has one. A program reads no output and tracks nothing (as
``controller=none``).
"""

from pathlib import Path

import numpy as np

from nnfbctl.controllers.base import NO_STATE
from nnfbctl.design.policies import Policy, policy_from_json
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.paths import display_path
from nnfbctl.kernel.protocols import Controller
from nnfbctl.kernel.pytree import component, field_values
from nnfbctl.kernel.registry import build_component, factory
from nnfbctl.kernel.types import DesignDocument

INITIAL_CONDITIONS = ("x0", "world")  # what a run may change of the design's plant


def plant_dims(plant):
    """``{"n": states, "m": inputs, "p": measured outputs y}`` of ``plant`` (no ``p`` without a
    ``y``), from shapes alone."""
    import jax

    x0 = jax.eval_shape(plant.initial_state)
    dims = {"n": int(np.prod(x0.shape)), "m": int(plant.n_inputs)}
    if "y" in plant.outputs:
        meas = jax.eval_shape(lambda x: plant.measure(0.0, x), x0)
        dims["p"] = int(np.prod(meas.y.shape))
    return dims


def model_differences(designed, plant):
    """The fields in which ``plant`` differs from the plant of the design, of the same type (its
    initial state, world and exogenous inputs aside)."""
    differing = []
    designed_values = field_values(designed)
    for name, b in field_values(plant).items():
        if name in INITIAL_CONDITIONS + plant.exogenous:
            continue
        a = designed_values[name]
        if (a is None) != (b is None) or (a is not None and (
                np.shape(a) != np.shape(b) or not np.allclose(a, b, rtol=1e-12, atol=0))):
            differing.append(name)
    return differing


@component
class Designed(Controller):
    policy: Policy
    model: object  # the design's plant: a value-gradient policy reads its g(x)

    needs = ()  # the policy's (the subclasses below), checked once it is known
    design_folder_key = "design"

    @factory("controller")
    @classmethod
    def create(cls, plant, design: DesignDocument | None = None):
        """``design``: the folder ``nnfb design`` wrote (its ``design.json``, read when the
        run is built)."""
        if design is None:
            raise ConfigError("design", "name the folder of a design (nnfb design ...; "
                              "controller.design=designs/DATE/TIME)")
        design, document = design
        designed_plant = build_component(document["config"]["plant"], "plant")
        run_plant = plant.without_actuator
        where = f"{display_path(design)} was designed for plant={document.get('plant')}"
        if type(designed_plant) is not type(run_plant):
            raise ConfigError("design", f"{where} (a {type(designed_plant).__name__}), not "
                              f"for a {type(run_plant).__name__}; run it on that plant")
        differing = model_differences(designed_plant, run_plant)
        if differing:
            raise ConfigError("design", f"{where} with other values of "
                              f"{', '.join(differing)}; run it on that plant")
        policy = policy_from_json(document["controller"], plant_dims(designed_plant),
                                  where=str(display_path(Path(design) / "design.json")))
        if not policy.needs:
            return DesignedProgram(policy, designed_plant)
        kind = DesignedFromOutput if "y" in policy.needs else DesignedFromState
        return kind(policy, designed_plant)

    def initial_state(self):
        return NO_STATE

    def control(self, t, meas, ref, z):
        value = self.policy.value(meas.x) if "x" in self.needs else None
        return self.policy(self.model, meas), NO_STATE, {} if value is None else {"value": value}

    def tracking_signals(self, meas, ref):
        return {"e": -(meas.y if "y" in self.needs else meas.x)}


@component
class DesignedFromState(Designed):
    needs = ("x",)


@component
class DesignedFromOutput(Designed):
    needs = ("y",)


@component
class DesignedProgram(Designed):
    """An open-loop program ``u(t)`` (:class:`~nnfbctl.design.policies.TimeProgram`)."""

    needs = ()

    def control(self, t, meas, ref, z):
        return self.policy.at(t), NO_STATE, {}

    def tracking_signals(self, meas, ref):
        return {}
