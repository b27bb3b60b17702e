"""What a factory receives from the run besides its config keys is declared per group
(``registry.INJECTED``) and checked when the factory is registered."""

import dataclasses

import pytest

from nnfbctl.config.build import build
from nnfbctl.config.compose import compose
from nnfbctl.config.schema import GainsSchema
from nnfbctl.kernel import registry
from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.registry import factory


def test_a_factory_asking_for_what_its_group_is_not_given_is_refused_at_registration():
    with pytest.raises((TypeError, RuntimeError)) as raised:  # 3.11 wraps __set_name__'s
        class Peeking:
            @factory("reference")
            @classmethod
            def create(cls, n_joints, plant):
                return cls()
    error = raised.value if isinstance(raised.value, TypeError) else raised.value.__cause__
    assert str(error).endswith("Peeking.create: a reference factory is not given plant by the "
                               "run (it is given n_joints; registry.INJECTED)")
    assert not any(t.endswith("Peeking.create") for t in registry.FACTORIES)


def test_a_factory_asking_for_what_its_group_is_given_registers():
    class Listening:
        @factory("controller")
        @classmethod
        def create(cls, plant, Kv, sampling=None, hidden: int = 3):
            return cls()

    target = f"{Listening.__module__}.{Listening.__qualname__}.create"
    try:
        assert registry.FACTORIES[target].owner is Listening
    finally:
        del registry.FACTORIES[target]


def test_the_gains_a_controller_is_given_are_the_gains_of_the_config():
    assert set(registry.GAINS) == {f.name for f in dataclasses.fields(GainsSchema)}


@pytest.mark.parametrize("key", ["plant", "reference", "Kv"])
def test_an_injected_name_is_not_a_config_key(key):
    cfg = compose(["controller=nn", f"+controller.{key}=1"])
    with pytest.raises(ConfigError, match=rf"^controller\.{key}: no such key; allowed: hidden"):
        build(cfg)


def test_a_factory_that_moved_is_found_under_its_old_target():
    """A run folder written before ``reinforcement.py`` was split names the old place."""
    new = registry.resolve("nnfbctl.controllers.nn.dral.DRAL.create", "controller")
    assert registry.resolve("nnfbctl.controllers.nn.reinforcement.DRAL.create",
                            "controller") is new
    for old, moved in registry.MOVED.items():
        assert registry.resolve(old, "controller").target == moved
