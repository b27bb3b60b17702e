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
    sampling: object = None  # closed_loop.Sampling of a sampled-data controller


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


def shared(key, make):
    """``make()`` once per distinct ``key`` (a repr of plain values): the members of a sweep
    share their unchanged plant and reference (components are immutable)."""
    if key not in _shared_components:
        if len(_shared_components) >= 256:
            _shared_components.clear()
        _shared_components[key] = make()
    return _shared_components[key]


def build_plant(plant_params, world_params):
    """The plant in its world, the world's values checked against the plant."""
    plant = build_component(plant_params, "plant")
    world = build_component(world_params, "world")
    return plant.with_world(world.bind(plant))


def build_sampling(sample_period, delay, sim):
    """The sampled-data plan of ``controller.sample_period`` / ``controller.sample_delay``."""
    from nnfbctl.engine.simulate import sampling_plan

    if sample_period is None:
        if delay:
            raise ConfigError("controller.sample_delay", "needs controller.sample_period")
        return None
    if isinstance(sample_period, bool) or not isinstance(sample_period, Number):
        raise ConfigError("controller.sample_period", f"must be a number of seconds or null, "
                          f"got {sample_period!r}")
    require_positive("controller.sample_period", sample_period)
    if not isinstance(delay, bool):
        raise ConfigError("controller.sample_delay", f"must be true or false, got {delay!r}")
    if sim["integrator"] not in ("rk4", "euler"):
        raise ConfigError("controller.sample_period", "a sampled-data controller needs a "
                          "fixed-step integrator (sim=rk4 or sim=euler)")
    try:
        return sampling_plan(sample_period, sim["dt"], delay)
    except ValueError as err:
        raise ConfigError("controller.sample_period", str(err).split(" ", 1)[1]) from None


def check_compatible(plant, controller, choices):
    """Refuse a controller that reads an output the plant does not measure, or the
    acceleration of a plant that does not provide it."""
    name = choices.get("controller") or type(controller).__name__
    missing = [o for o in controller.needs if o not in plant.measured_outputs]
    if missing:
        raise ConfigError("controller", f"{name} needs the measured output(s) "
                          f"{', '.join(missing)}, which this plant does not measure (measured: "
                          f"{', '.join(plant.measured_outputs)}; see world.measured)")
    if controller.uses_acceleration and not plant.provides_acceleration:
        raise ConfigError("controller", f"{name} adapts on the joint acceleration, which this "
                          "plant does not provide")


def build(cfg, choices=None):
    """Check the whole config and build the components of one run. ``cfg`` is the composed
    config or its :func:`job_config`; ``choices`` (the config-group options) name components in
    messages."""
    job = cfg if isinstance(cfg, dict) else job_config(cfg)
    for key in job:
        if key not in JOB_KEYS:
            raise ConfigError(key, f"unknown top-level key; allowed: {', '.join(JOB_KEYS)}")
    check_targets(job)
    sim, record = job["sim"], job["record"]
    check_sim(sim)
    check_record(record, sim["t_final"])
    plant = shared(("plant", repr(job["plant"]), repr(job["world"])),
                   lambda: build_plant(job["plant"], job["world"]))
    n = plant.n_joints
    gains = build_gains(job["gains"], n)
    reference = shared(("reference", repr(job["reference"]), n),
                       lambda: build_component(job["reference"], "reference", n_joints=n))
    controller_params = dict(job["controller"])
    sampling = build_sampling(controller_params.pop("sample_period", None),
                              controller_params.pop("sample_delay", False), sim)
    controller = build_component(controller_params, "controller", plant=plant, **gains)
    check_compatible(plant, controller, choices or {})
    return Setup(plant, controller, reference, dict(sim), dict(record), sampling)
