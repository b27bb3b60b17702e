"""The component factories a config may name by ``_target_``, and nothing else.

A factory is marked where it is defined::

    class PD:
        @factory("controller")
        @classmethod
        def create(cls, Kv, Lam): ...

which records ``nnfbctl.controllers.classical.pd.PD.create`` as a controller factory when the
class is created. :func:`resolve` turns a ``_target_`` string into a factory by importing the
module the string names (only modules of the component packages, subpackages included) and
looking the whole string up in the registry: no attribute of anything is walked, so a string
that reaches some other callable through a module's imports (``nnfbctl.cli.os.system``) names
nothing.
"""

import importlib
import importlib.util
import inspect
import pkgutil
from dataclasses import dataclass

COMPONENT_PACKAGES = {
    "plant": "nnfbctl.plants",
    "controller": "nnfbctl.controllers",
    "reference": "nnfbctl.references",
    "world": "nnfbctl.plants",
    "actuator": "nnfbctl.actuators",
    "method": "nnfbctl.design.methods",  # nnfb design's methods
}


GAINS = ("Kv", "Lam", "Kp")
"""The ``gains`` of a run (``conf/config.yaml``), handed to a controller factory as matrices."""

INJECTED = {
    "plant": frozenset(),
    "world": frozenset(),
    "actuator": frozenset({"n_inputs"}),
    "reference": frozenset({"n_joints"}),
    "controller": frozenset({"plant", "sampling", "reference", *GAINS}),
    "method": frozenset({"plant"}),
}
"""What a factory of each group may receive from the run besides its own config keys, by
parameter name: ``plant`` (the built plant, in its world and behind its actuator),
``sampling`` (the sampling plan of a sampled-data controller, ``None`` for a continuous one),
``reference`` (the built reference), the :data:`GAINS`, ``n_inputs`` and ``n_joints`` (the
plant's). These names are never config keys; a factory that asks for one its group is not
given is refused when it is registered."""

RUN_CONTEXT = frozenset().union(*INJECTED.values())


@dataclass(frozen=True)
class Factory:
    group: str
    owner: type
    name: str

    @property
    def target(self):
        return f"{self.owner.__module__}.{self.owner.__qualname__}.{self.name}"

    def __call__(self, *args, **kwargs):
        return getattr(self.owner, self.name)(*args, **kwargs)

    @property
    def function(self):
        """The callable itself (for its signature)."""
        return getattr(self.owner, self.name)


FACTORIES: dict[str, Factory] = {}


class factory:  # noqa: N801 - used as a decorator
    """Mark a (static or class) method as the factory of a component of ``group``."""

    def __init__(self, group):
        if group not in COMPONENT_PACKAGES:
            raise ValueError(f"unknown component group {group!r}")
        self.group = group
        self.method = None

    def __call__(self, method):
        self.method = method
        return self

    def __set_name__(self, owner, name):
        setattr(owner, name, self.method)
        register(self.group, owner, name)


def register(group, owner, name):
    """Record ``owner.name`` as a factory of ``group`` (for a factory a subclass inherits),
    refusing one that asks for a value of the run its group is not given (:data:`INJECTED`)."""
    entry = Factory(group, owner, name)
    asked = set(inspect.signature(entry.function).parameters) & RUN_CONTEXT
    refused = sorted(asked - INJECTED[group])
    if refused:
        given = ", ".join(sorted(INJECTED[group])) or "nothing"
        raise TypeError(f"{entry.target}: a {group} factory is not given {', '.join(refused)} "
                        f"by the run (it is given {given}; registry.INJECTED)")
    FACTORIES[entry.target] = entry


class UnknownTarget(LookupError):
    """``_target_`` names no factory of the group."""


def _import_named_module(target, package):
    """Import the longest prefix of ``target`` that is a module inside ``package``."""
    parts = target.split(".")
    for end in range(len(parts) - 1, 0, -1):
        name = ".".join(parts[:end])
        if name != package and not name.startswith(package + "."):
            continue
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            spec = None
        if spec is not None:
            importlib.import_module(name)
            return


def known(group):
    """Every factory of ``group`` (imports the group's modules, subpackages included)."""
    package = importlib.import_module(COMPONENT_PACKAGES[group])
    for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
        importlib.import_module(info.name)
    return sorted(t for t, f in FACTORIES.items() if f.group == group)


def resolve(target, group):
    """The factory of ``group`` that ``target`` names; :class:`UnknownTarget` otherwise."""
    if isinstance(target, str):
        _import_named_module(target, COMPONENT_PACKAGES[group])
        entry = FACTORIES.get(target)
        if entry is not None and entry.group == group:
            return entry
    raise UnknownTarget(target)
