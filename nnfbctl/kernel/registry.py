"""The component factories a config may name by ``_target_``, and nothing else.

A factory is marked where it is defined::

    class PD:
        @factory("controller")
        @classmethod
        def create(cls, Kv, Lam): ...

which records ``nnfbctl.controllers.classical.pd.PD.create`` as a controller factory when the class
is created. :func:`resolve` turns a ``_target_`` string into a factory by importing the module the
string names (only modules of the component packages, subpackages included) and looking the whole
string up in the registry: no attribute of anything is walked, so a string that reaches some other
callable through a module's imports (``nnfbctl.commands.cli.os.system``) names nothing."""

import functools
import importlib
import importlib.util
import inspect
import pkgutil
from dataclasses import dataclass
from numbers import Number

from nnfbctl.kernel.errors import ConfigError, numeric_array, show
from nnfbctl.kernel.errors import allowed as allowed_names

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


MOVED = {
    "nnfbctl.controllers.nn.reinforcement.DRAL.create": "nnfbctl.controllers.nn.dral.DRAL.create",
    "nnfbctl.controllers.nn.reinforcement.CriticNN.create":
        "nnfbctl.controllers.nn.critic_nn.CriticNN.create",
}
"""Factories that moved, by their old ``_target_``: the run folders written before still
reproduce (their ``config.yaml`` names the old place)."""


def resolve(target, group):
    """The factory of ``group`` that ``target`` names; :class:`UnknownTarget` otherwise."""
    if isinstance(target, str):
        target = MOVED.get(target, target)
        _import_named_module(target, COMPONENT_PACKAGES[group])
        entry = FACTORIES.get(target)
        if entry is not None and entry.group == group:
            return entry
    raise UnknownTarget(target)


# Building a component from its config node: the one call every construction passes through.


def resolve_target(target, key):
    """The registered factory named by ``target`` at config key ``key`` (``plant._target_``)."""
    group = key.rpartition("._target_")[0]
    if not isinstance(target, str):
        raise ConfigError(key, f"must be the name of a factory, got {target!r}")
    if group not in COMPONENT_PACKAGES:
        raise ConfigError(key, f"{target!r} is refused: only the plant, controller and "
                          "reference of a config name a factory")
    try:
        return _resolve_cached(target, group)
    except UnknownTarget:
        names = ", ".join(t.rsplit(".", 2)[-2] + "." + t.rsplit(".", 1)[-1]
                          for t in known(group))
        raise ConfigError(key, f"{target!r} is refused: not a {group} factory of nnfb "
                          f"(known: {names}; nnfb list {group})") from None


@functools.lru_cache(maxsize=256)
def _resolve_cached(target, group):
    return resolve(target, group)


SCALAR_KINDS = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def _type_error(parameter, value):
    """A message if ``value`` does not fit the factory ``parameter``: its annotation (``float``,
    ``int``, ``bool``, ``str``: a single value of that kind) or else the type of its default (a
    number or a list of numbers for a numeric default; the factory checks the shape)."""
    kind = parameter.annotation
    if kind not in SCALAR_KINDS:
        default = parameter.default
        kind = next((k for k in (bool, str) if isinstance(default, k)), None)
        if kind is None and isinstance(default, Number | tuple | list):
            kind = list
    if kind is None or _fits(kind, value):
        return None
    allowed = SCALAR_KINDS.get(kind, "a number or a list of numbers")
    return f"must be {allowed}, got {show(value)}"


def _fits(kind, value):
    is_number = isinstance(value, Number) and not isinstance(value, bool)
    if kind in (bool, str):
        return isinstance(value, kind)
    if kind is int:
        return is_number and isinstance(value, int)
    if kind is float or is_number:
        return is_number
    try:  # a number or a rectangular list of numbers
        numeric_array(None, value)
    except ConfigError:
        return False
    return isinstance(value, list)


@functools.lru_cache(maxsize=256)
def _signature(target):
    return inspect.signature(target)


def build_component(params, group, **context):
    """Call ``params["_target_"]`` with the other keys plus the ``context`` values it accepts
    (those its group is given: :data:`INJECTED`)."""
    unexpected = set(context) - INJECTED[group]
    if unexpected:
        raise TypeError(f"a {group} factory is not given {sorted(unexpected)}")
    params = dict(params)
    target = resolve_target(params.pop("_target_"), f"{group}._target_")
    signature = _signature(target.function)
    accepted = [
        name for name, p in signature.parameters.items()
        if name not in context and p.kind is not inspect.Parameter.VAR_KEYWORD
    ]
    for key, value in params.items():
        if key not in accepted:
            raise ConfigError(f"{group}.{key}", no_such_key(accepted))
        message = _type_error(signature.parameters[key], value)
        if message:
            raise ConfigError(f"{group}.{key}", message)
    extra = {k: v for k, v in context.items() if k in signature.parameters}
    try:
        return target(**params, **extra)
    except ConfigError as err:
        raise err.under(group) from None
    except (ValueError, TypeError) as err:
        raise ConfigError(group, str(err)) from None


def no_such_key(allowed):
    return f"no such key; {allowed_names(k for k in allowed if k != '_target_')}"
