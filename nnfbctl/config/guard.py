"""What a composed config may make Hydra do: a config is data.

Hydra itself instantiates objects from the ``hydra`` node (launcher, sweeper and its sampler,
callbacks), configures logging from it (``logging.config.dictConfig`` calls any callable named by
``()`` or ``class``) and sets environment variables of jobs and the worker processes they start
(``hydra.job.env_set``). Every config Hydra composes passes :func:`check_composed` first (the
check is installed on Hydra's config loader, so it covers runs, sweeps, sweep members, ``--cfg``,
tab completion and ``nnfb tune``):

* a ``_target_`` in the ``hydra`` node is allowed only where Hydra instantiates one, and must name
  a class that the named module itself holds (no attribute walk) and that subclasses the plugin
  type of that place (``Launcher``, ``Sweeper``, optuna's ``BaseSampler``, ``Callback``);
* the logging configs name only handler, formatter and filter classes of the standard library,
  and streams only ``ext://sys.stdout`` and ``ext://sys.stderr``;
* ``hydra.job.env_set`` and the sweeper's ``custom_search_space`` are refused, and the Ray
  launcher's ``ray.init`` takes a fixed set of keys (no ``runtime_env``, whose hooks run code);
* every config-group choice is a plain option name (no ``../`` out of the config search path);
* which of Hydra's settings a config file and the command line may change at all (logging
  destinations, callbacks, folders, search path) is :mod:`nnfbctl.config.hydra_settings`.

The job's own ``_target_`` keys are checked against the component registry by
:mod:`nnfbctl.config.build`.
"""

import importlib
import logging
import re

from omegaconf import DictConfig, ListConfig

from nnfbctl.config import hydra_settings
from nnfbctl.kernel.errors import ConfigError

OPTION_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
PLUGIN_PACKAGES = ("hydra.", "hydra_plugins.", "nnfbctl.", "optuna.")
LOGGING_MODULES = ("logging", "logging.handlers", "colorlog")
LOGGING_BASES = (logging.Handler, logging.Formatter, logging.Filter)
STREAMS = ("ext://sys.stdout", "ext://sys.stderr")
RAY_INIT_KEYS = ("address", "num_cpus", "num_gpus", "resources", "object_store_memory",
                 "local_mode", "ignore_reinit_error", "include_dashboard", "dashboard_host",
                 "dashboard_port", "namespace", "logging_level", "log_to_driver", "_temp_dir",
                 "configure_logging")


def _plugin_base(path):
    """The type a ``_target_`` at ``hydra.<path>`` must subclass, or ``None`` if none may be
    there."""
    if path == ("launcher",):
        from hydra.plugins.launcher import Launcher

        return Launcher
    if path == ("sweeper",):
        from hydra.plugins.sweeper import Sweeper

        return Sweeper
    if path == ("sweeper", "sampler"):
        from optuna.samplers import BaseSampler

        return BaseSampler
    if len(path) == 2 and path[0] == "callbacks":
        from hydra.experimental.callback import Callback

        return Callback
    return None


def class_in_module(target, modules):
    """The class ``target`` (``module.Name``) names, looked up in the module's own namespace
    after importing that module only, if it is one of ``modules`` or inside one of the packages
    ``modules`` lists with a trailing dot; ``None`` if it names no class there."""
    if not isinstance(target, str) or "." not in target:
        return None
    module_name, _, name = target.rpartition(".")
    if not any(module_name == m or (m.endswith(".") and module_name.startswith(m))
               for m in modules):
        return None
    try:
        module = importlib.import_module(module_name)
    except ImportError:
        return None
    obj = vars(module).get(name)
    return obj if isinstance(obj, type) else None


def _value(node, key, key_text):
    """``node[key]`` resolved; a value that cannot be resolved is refused."""
    try:
        return node[key]
    except Exception as ex:  # noqa: BLE001 - any failure to resolve is a refusal
        raise ConfigError(key_text, f"cannot be resolved: {ex}") from None


def _items(node):
    if isinstance(node, DictConfig):
        return [(str(k), k) for k in node.keys()]
    if isinstance(node, ListConfig):
        return [(f"[{i}]", i) for i in range(len(node))]
    return []


def _check_targets(node, path):
    for label, key in _items(node):
        key_text = ".".join(("hydra", *path, label))
        child = node._get_node(key)
        if label == "_target_":
            target = _value(node, key, key_text)
            base = _plugin_base(path)
            cls = class_in_module(target, PLUGIN_PACKAGES) if base is not None else None
            if cls is None or not issubclass(cls, base):
                where = f"a {base.__name__} class" if base is not None else "nothing"
                raise ConfigError(key_text, f"{target!r} is refused: Hydra may instantiate "
                                  f"{where} here")
        elif isinstance(child, DictConfig | ListConfig):
            _check_targets(child, (*path, label))


def _check_logging(node, prefix):
    for label, key in _items(node):
        key_text = f"{prefix}.{label}"
        child = node._get_node(key)
        if isinstance(child, DictConfig | ListConfig):
            _check_logging(child, key_text)
            continue
        if label in ("()", "class"):
            value = _value(node, key, key_text)
            cls = class_in_module(value, LOGGING_MODULES)
            if cls is None or not issubclass(cls, LOGGING_BASES):
                raise ConfigError(key_text, f"{value!r} is refused: logging may use handler, "
                                  "formatter and filter classes of the standard library only")
            continue
        value = child._value()
        if isinstance(value, str) and value.startswith("ext://") and value not in STREAMS:
            raise ConfigError(key_text, f"{value!r} is refused: allowed {', '.join(STREAMS)}")


def check_hydra_node(hydra):
    _check_targets(hydra, ())
    for name in ("job_logging", "hydra_logging"):
        if name in hydra and isinstance(hydra._get_node(name), DictConfig):
            _check_logging(hydra._get_node(name), f"hydra.{name}")
    env_set = hydra.get("job", {}).get("env_set")
    if env_set:
        raise ConfigError("hydra.job.env_set", "refused: a config may not set environment "
                          "variables of nnfb's processes (set them in the shell)")
    sweeper = hydra.get("sweeper") or {}
    if sweeper.get("custom_search_space") is not None:
        raise ConfigError("hydra.sweeper.custom_search_space", "refused: it names code to "
                          "run; give the search space in hydra.sweeper.params")
    ray = (hydra.get("launcher") or {}).get("ray") or {}
    for key in ray.get("init") or {}:
        if key not in RAY_INIT_KEYS:
            raise ConfigError(f"hydra.launcher.ray.init.{key}", "refused; allowed: "
                              f"{', '.join(RAY_INIT_KEYS)}")
    if "runtime_env" in (ray.get("remote") or {}):
        raise ConfigError("hydra.launcher.ray.remote.runtime_env", "refused: its hooks run "
                          "code")


def check_choices(choices):
    for group, option in choices.items():
        if option is not None and not OPTION_NAME.match(str(option)):
            raise ConfigError(f"{group}={option}", "refused: an option is the name of a "
                              "config file of the group (nnfb list shows them)")


def check_composed(cfg):
    hydra = cfg.get("hydra") if isinstance(cfg, DictConfig) else None
    if hydra is None:
        return
    runtime = hydra.get("runtime") or {}
    check_choices(dict(runtime.get("choices") or {}))
    check_hydra_node(hydra)
    hydra_settings.check_composed(hydra)


def check_override_lines(overrides):
    """The command line's overrides of Hydra's settings, before anything is composed (a
    ``pkg://`` search path imports its module while the config is composed)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides or ()))
    except HydraException:  # malformed: Hydra's own parse reports it
        return
    hydra_settings.check_overrides(parsed)


def install():
    """Check every config Hydra's config loader composes (idempotent)."""
    from hydra._internal.config_loader_impl import ConfigLoaderImpl

    load = ConfigLoaderImpl.load_configuration
    if getattr(load, "nnfb_checked", False):
        return
    load_single = ConfigLoaderImpl._load_single_config

    def load_configuration(self, config_name, overrides, *args, **kwargs):
        check_override_lines(overrides)
        cfg = load(self, config_name, overrides, *args, **kwargs)
        check_composed(cfg)
        return cfg

    def load_single_config(self, default, repo):
        result = load_single(self, default, repo)
        hydra_settings.check_loaded(default, result)
        return result

    load_configuration.nnfb_checked = True
    ConfigLoaderImpl.load_configuration = load_configuration
    ConfigLoaderImpl._load_single_config = load_single_config
