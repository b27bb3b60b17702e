"""Declared capabilities: what a plant offers and a controller requires decides a refusal, not
a probe of attributes (the whole plant x controller matrix of refusals follows from the
declarations in ``test_conformance.py::declared_refusal``)."""

import ast
from pathlib import Path

import jax.numpy as jnp
import pytest

import nnfbctl
from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.controllers.adaptive.adaptive_ct import AdaptiveComputedTorque
from nnfbctl.controllers.classical.pd import PD
from nnfbctl.controllers.nn.lewis_nn import LewisNN
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.protocols import CAPABILITIES, Controller
from nnfbctl.kernel.pytree import component, field_values
from nnfbctl.kernel.types import Measurement
from nnfbctl.networks.inputs import NNInput
from nnfbctl.networks.tuning import tracking_lyapunov
from nnfbctl.plants.mechanical import MechanicalPlant
from nnfbctl.plants.twolink import TwoLinkArm


@component
class ArmWithoutModel(MechanicalPlant):
    """The two-link arm declaring nothing: its ``model`` is there, but not offered."""

    capabilities = frozenset()


def arm_without_model():
    return ArmWithoutModel(**field_values(TwoLinkArm.create()))


def test_an_unknown_capability_is_refused_when_the_class_is_made():
    with pytest.raises(TypeError, match=r"requires unknown capabilities \['telepathy'\]"):
        type("Telepathic", (PD,), {"requires": frozenset({"telepathy"})})


def test_the_acceleration_requirement_asks_for_adapt():
    assert AdaptiveComputedTorque.uses_acceleration and not PD.uses_acceleration
    with pytest.raises(TypeError, match="uses the acceleration but defines no adapt"):
        type("Hasty", (Controller,), {"requires": frozenset({"acceleration"}),
                                      "initial_state": lambda self: None,
                                      "control": lambda self, *a: None})


def test_a_factory_requirement_follows_the_declaration_not_the_attribute():
    """The arm still has a ``model`` attribute; declaring no rigid-body model is what counts."""
    plant = arm_without_model()
    with pytest.raises(ConfigError) as refused:
        NNInput.create("preprocessed", plant)
    assert str(refused.value).startswith(
        f"input: input=preprocessed (the model names the revolute joints; else input=plain) "
        f"needs {CAPABILITIES['rigid_body_model']}, got ArmWithoutModel")
    assert NNInput.create("preprocessed", TwoLinkArm.create()).revolute == (0, 1)


def test_a_model_free_law_logs_the_model_diagnostic_only_where_there_is_a_model():
    meas = Measurement(q=jnp.zeros(2), qdot=jnp.zeros(2))
    r = jnp.array([1.0, -1.0])
    assert tracking_lyapunov(arm_without_model(), 0.0, meas, r) == {}
    with_model = tracking_lyapunov(TwoLinkArm.create(), 0.0, meas, r)["lyapunov_r"]
    M = TwoLinkArm.create().model.M(meas.q)
    assert float(with_model) == pytest.approx(0.5 * float(r @ M @ r), rel=1e-12)
    assert not LewisNN.requires  # so it is not refused on a plant without a model


def test_an_actuator_passes_the_capabilities_on_but_the_contact_surface():
    """``nn_force``'s force law is written for the bare arm on its surface."""
    with pytest.raises(ConfigError) as refused:
        build(compose(["plant=twolink_surface", "controller=nn_force", "actuator=deadzone"]),
              {"controller": "nn_force"})
    assert str(refused.value) == (
        f"controller: nn_force needs {CAPABILITIES['contact_surface']} "
        f"(plant=twolink_surface), got ActuatedPlant")
    behind = build(compose(["plant=linear", "controller=adaptive_critic",
                            "actuator=saturation"]))
    assert "input_affine" in behind.plant.capabilities
    assert behind.plant.without_actuator is behind.plant.plant


def test_an_actuated_plant_answers_every_declaration_of_the_protocol_as_its_plant():
    """Each class-level declaration of ``Plant`` (outputs, names, time, capabilities, ...)
    read through an actuator is the plant's own: a discrete-time plant behind a saturation
    keeps its ``discrete_time`` and ``sample_time``."""
    from typing import ClassVar, get_origin, get_type_hints

    from nnfbctl.kernel.protocols import Plant

    declared = [name for name, hint in get_type_hints(Plant, include_extras=True).items()
                if get_origin(hint) is ClassVar]
    assert {"discrete_time", "sample_time", "outputs", "capabilities"} <= set(declared)
    for overrides in (["plant=linear_discrete", "sim=map", "controller=none"],
                      ["plant=twolink", "controller=pd"]):
        actuated = build(compose([*overrides, "actuator=saturation"])).plant
        plant = actuated.without_actuator
        for name in declared:
            assert getattr(actuated, name) == getattr(plant, name), (overrides, name)
    assert actuated.sample_time is None and plant.discrete_time is False


PROBED = {"plant", "controller", "reference", "actuator", "model", "meas", "designed", "world"}


def test_no_component_probes_another_for_an_attribute():
    """Outside the declarations, no ``getattr``/``hasattr`` on a plant, controller, reference,
    actuator, model or measurement anywhere in the package."""
    package = Path(nnfbctl.__file__).parent
    probes = []
    for path in sorted(package.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id in ("getattr", "hasattr") and node.args):
                target = node.args[0]
                while isinstance(target, ast.Attribute):
                    target = target.value
                if isinstance(target, ast.Name) and target.id in PROBED:
                    probes.append(f"{path.relative_to(package.parent)}:{node.lineno}")
    assert probes == []
