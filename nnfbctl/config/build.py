"""From a composed config to components, refusing bad input before anything runs.

* ``_target_`` may name only a registered component factory of its group (a config cannot run
  code; :mod:`nnfbctl.registry`).
* A component node's keys are checked against its target's signature (unknown key, wrong type).
* Values are checked by the components themselves and reported under their group's key.
"""

import functools
import inspect
from dataclasses import dataclass
from numbers import Number

import jax.numpy as jnp
from omegaconf import DictConfig, ListConfig, OmegaConf

from nnfbctl import registry
from nnfbctl.config.schema import INTEGRATORS, SINKS
from nnfbctl.errors import ConfigError, gain_matrix, require_positive

COMPONENT_GROUPS = tuple(registry.COMPONENT_PACKAGES)
JOB_KEYS = (*COMPONENT_GROUPS, "gains", "sim", "record", "objective")


def check_targets(node, path=""):
    """Refuse any ``_target_`` of the job's resolved config that does not name a factory of its
    component group (:mod:`nnfbctl.registry`); nothing else in a job is ever instantiated."""
    if isinstance(node, dict):
        for key, value in node.items():
            child_path = f"{path}.{key}" if path else str(key)
            if key == "_target_":
                resolve_target(value, child_path)
            else:
                check_targets(value, child_path)
    elif isinstance(node, list):
        for i, item in enumerate(node):
            check_targets(item, f"{path}[{i}]")


def resolve_target(target, key):
    """The registered factory named by ``target`` at config key ``key`` (``plant._target_``)."""
    group = key.rpartition("._target_")[0]
    if not isinstance(target, str):
        raise ConfigError(key, f"must be the name of a factory, got {target!r}")
    if group not in registry.COMPONENT_PACKAGES:
        raise ConfigError(key, f"{target!r} is refused: only the plant, controller and "
                          "reference of a config name a factory")
    try:
        return _resolve_cached(target, group)
    except registry.UnknownTarget:
        names = ", ".join(t.rsplit(".", 2)[-2] + "." + t.rsplit(".", 1)[-1]
                          for t in registry.known(group))
        raise ConfigError(key, f"{target!r} is refused: not a {group} factory of nnfb "
                          f"(known: {names}; nnfb list {group})") from None


@functools.lru_cache(maxsize=256)
def _resolve_cached(target, group):
    return registry.resolve(target, group)


def _type_error(default, value):
    """A message if ``value`` does not fit the type of the parameter's ``default``."""
    is_number = isinstance(value, Number) and not isinstance(value, bool)
    if isinstance(default, bool):
        return None if isinstance(value, bool) else "must be true or false"
    if isinstance(default, Number):
        if is_number:
            return None
        if isinstance(value, list) and all(isinstance(v, Number) for v in value):
            return None
        return f"must be a number, got {value!r}"
    if isinstance(default, tuple | list):
        if is_number or (isinstance(value, list) and all(
                isinstance(v, Number | list) and not isinstance(v, bool) for v in value)):
            return None
        return f"must be a number or a list of numbers, got {value!r}"
    if isinstance(default, str) and not isinstance(value, str):
        return f"must be a string, got {value!r}"
    return None


@functools.lru_cache(maxsize=256)
def _signature(target):
    return inspect.signature(target)


def build_component(params, group, **context):
    """Call ``params["_target_"]`` with the other keys plus the ``context`` values it accepts."""
    params = dict(params)
    target = resolve_target(params.pop("_target_"), f"{group}._target_")
    signature = _signature(target.function)
    accepted = [
        name for name, p in signature.parameters.items()
        if name not in context and p.kind is not inspect.Parameter.VAR_KEYWORD
    ]
    for key, value in params.items():
        if key not in accepted:
            raise ConfigError(f"{group}.{key}", f"unknown key; allowed: {', '.join(accepted)}")
        message = _type_error(signature.parameters[key].default, value)
        if message:
            raise ConfigError(f"{group}.{key}", message)
    extra = {k: v for k, v in context.items() if k in signature.parameters}
    try:
        return target(**params, **extra)
    except ConfigError as err:
        raise err.under(group) from None
    except (ValueError, TypeError) as err:
        raise ConfigError(group, str(err)) from None


@dataclass
class Setup:
    """Everything one run needs, built and checked."""

    plant: object
    controller: object
    reference: object
    sim: dict
    record: dict


def check_sim(sim):
    if sim["integrator"] not in INTEGRATORS:
        raise ConfigError("sim.integrator", f"must be one of {list(INTEGRATORS)}, "
                          f"got {sim['integrator']!r}")
    for key in ("dt", "t_final", "bound", "rtol", "atol"):
        require_positive(f"sim.{key}", sim[key])


def check_record(record, t_final):
    if record["every"] < 1:
        raise ConfigError("record.every", f"must be an integer >= 1, got {record['every']}")
    require_positive("record.final_window", record["final_window"])
    require_positive("record.pe_window", record["pe_window"])
    unknown = [s for s in record["sinks"] if s not in SINKS]
    if unknown:
        raise ConfigError("record.sinks", f"unknown sink {unknown[0]!r}; allowed: {list(SINKS)}")


def build_gains(gains, n):
    return {name: jnp.asarray(gain_matrix(f"gains.{name}", value, n))
            for name, value in gains.items()}


def job_config(cfg):
    """The job's config resolved to plain dicts and lists, without Hydra's own node."""
    job = {}
    for key in cfg:
        if key != "hydra":
            value = cfg[key]
            is_node = isinstance(value, DictConfig | ListConfig)
            job[key] = OmegaConf.to_container(value, resolve=True) if is_node else value
    return job


def config_text(job):
    """The resolved job config (from :func:`job_config`) as YAML."""
    import yaml

    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(job, Dumper=dumper, sort_keys=False, default_flow_style=False)


_shared_components = {}


def shared_component(params, group, **context):
    """:func:`build_component` for a component that needs nothing but plain values, built once
    per distinct config: the members of a sweep share their unchanged plant and reference
    (components are immutable)."""
    key = (group, repr(params), repr(context))
    if key not in _shared_components:
        if len(_shared_components) >= 256:
            _shared_components.clear()
        _shared_components[key] = build_component(params, group, **context)
    return _shared_components[key]


def build(cfg):
    """Check the whole config and build the components of one run. ``cfg`` is the composed
    config or its :func:`job_config`."""
    job = cfg if isinstance(cfg, dict) else job_config(cfg)
    for key in job:
        if key not in JOB_KEYS:
            raise ConfigError(key, f"unknown top-level key; allowed: {', '.join(JOB_KEYS)}")
    check_targets(job)
    sim, record = job["sim"], job["record"]
    check_sim(sim)
    check_record(record, sim["t_final"])
    plant = shared_component(job["plant"], "plant")
    n = plant.n_joints
    gains = build_gains(job["gains"], n)
    reference = shared_component(job["reference"], "reference", n_joints=n)
    controller = build_component(job["controller"], "controller", plant=plant, **gains)
    return Setup(plant, controller, reference, dict(sim), dict(record))
