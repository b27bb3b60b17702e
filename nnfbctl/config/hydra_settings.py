"""Which of Hydra's settings a config file or the command line may change.

Hydra's own settings decide where a run writes (run and sweep folders, the output subdir, the
job name), which files and sockets its log reaches (``job_logging``), which code runs around a
job (callbacks, launcher, sweeper) and which modules are imported while composing
(``searchpath``). A config file is data that people share, so:

* **config files** other than nnfb's primary configs (``conf/config.yaml``, ``conf/design.yaml``),
  the ``hydra/...`` options nnfb ships in ``conf/hydra/`` (:data:`NNFB_HYDRA_OPTIONS`: the Ray
  launcher for an existing cluster) and Hydra's own ``hydra/...`` option files shipped in Python
  packages set only the sweep:
  ``hydra.mode``, ``hydra.sweeper.params`` and the sweeper's plain settings
  (:data:`FILE_SETTINGS`). An experiment, a component option, a file of ``--config-dir`` or of a
  search path that sets anything else is refused, naming the file and the key;
* **the command line** (and what is replayed from it) may add a callback of Hydra's or a plugin's
  but not change or remove nnfb's (nor add one of nnfb's classes again), gives the
  log only levels and formats (the destinations are nnfb's console and the run folder's
  ``app.log``; any other destination is the shell's: ``nnfb run ... 2>&1 | tee FILE``), may
  delete no Hydra setting, and adds search paths of folders only (``file://``, never ``pkg://``,
  which imports a module while composing);
* **every composed config**, wherever its values came from: the callbacks are exactly those of
  the primary config, every log handler is one of Hydra's shipped handlers, the folders and the
  job name hold no control character, the output subdir and the sweep subdir stay inside their
  folder (no absolute path, no ``..``), and the run folder is not empty.
"""

import functools
import re
from importlib import resources
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.paths import CONF_DIR, display_path

PRIMARY_CONFIGS = ("config", "design")
NNFB_HYDRA_OPTIONS = ("hydra/launcher/ray_cluster",)  # Hydra options nnfb ships in conf/hydra/
NNFB_CALLBACKS = ("run_folder", "sweep_summary")  # the names conf/ gives nnfb's callbacks
# what a config file that is not nnfb's primary config may set under ``hydra`` (prefixes)
FILE_SETTINGS = ("mode", "sweeper.params", "sweeper.direction", "sweeper.n_trials",
                 "sweeper.n_jobs", "sweeper.study_name", "sweeper.sampler.seed")
TRUSTED_PACKAGES = ("pkg://hydra.conf", "pkg://hydra_plugins.")
LOGGING_NODES = ("job_logging", "hydra_logging")
LOG_OVERRIDABLE = ("level", "format", "datefmt", "disable_existing_loggers")
CONTROL = re.compile(r"[\x00-\x1f\x7f]")
JOB_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


def _leaves(node, prefix=()):
    """The dotted keys of the values in ``node`` (a DictConfig or ListConfig)."""
    if isinstance(node, DictConfig):
        items = [(str(k), node._get_node(k)) for k in node.keys()]
    elif isinstance(node, ListConfig):
        items = [(str(i), node._get_node(i)) for i in range(len(node))]
    else:
        return [prefix]
    if not items:
        return [prefix]
    keys = []
    for label, child in items:
        keys += _leaves(child, (*prefix, label)) if isinstance(child, DictConfig | ListConfig) \
            else [(*prefix, label)]
    return keys


def _allowed_in_a_file(key):
    dotted = ".".join(key)
    return any(dotted == p or dotted.startswith(p + ".") for p in FILE_SETTINGS)


def trusted_source(default, result):
    """Whether the file behind ``result`` may set Hydra's settings: nnfb's primary config from
    nnfb's own config folder, or a ``hydra/...`` option that Hydra or a plugin ships in code."""
    if result.path.startswith("structured://"):
        return True  # registered in Python by Hydra, a plugin or nnfb (no file can add one)
    if default.config_path in NNFB_HYDRA_OPTIONS and _is_conf_dir(result):
        return True
    if default.config_path.startswith("hydra/"):
        return result.path.startswith(TRUSTED_PACKAGES)
    return default.primary and default.config_path in PRIMARY_CONFIGS and _is_conf_dir(result)


def _is_conf_dir(result):
    return result.path.startswith("file://") and \
        Path(result.path[len("file://"):]).resolve() == CONF_DIR.resolve()


def _file_of(default, result):
    """The file a loaded config came from, as a message names it."""
    if result.path.startswith("file://"):
        return display_path(Path(result.path[len("file://"):]) / f"{default.config_path}.yaml")
    return f"{result.path}{default.config_path}.yaml"


def check_loaded(default, result):
    """Refuse a config file that sets Hydra's settings it may not set, and a primary config
    that is not nnfb's."""
    if default.primary and not (default.config_path in PRIMARY_CONFIGS and _is_conf_dir(result)):
        raise ConfigError("--config-path/--config-name", f"{_file_of(default, result)} is not "
                          f"one of nnfb's configs; nnfb runs conf/config.yaml (nnfb run) and "
                          f"conf/design.yaml (nnfb design); give yours as experiment=NAME")
    config = result.config
    if trusted_source(default, result) or not isinstance(config, DictConfig) \
            or "hydra" not in config:
        return
    hydra = config._get_node("hydra")
    for key in _leaves(hydra) if isinstance(hydra, DictConfig) else [()]:
        if not _allowed_in_a_file(key):
            raise ConfigError(".".join(("hydra", *key)), f"refused in {_file_of(default, result)}: "
                              f"a config file may set only hydra.{', hydra.'.join(FILE_SETTINGS)}"
                              " (nnfb's own settings are in conf/config.yaml)")


def check_overrides(overrides):
    """Refuse command-line overrides of Hydra's settings that are not the user's to give."""
    for override in overrides:
        if not override.is_hydra_override():
            continue
        key = override.key_or_group
        if "/" in key:  # a choice of a hydra/... group: its options are the shipped files
            continue
        path = key.split(".")[1:]
        if path[:1] == ["callbacks"] and (len(path) < 2 or path[1] in NNFB_CALLBACKS
                                          or override.is_delete()):
            raise ConfigError(key, "refused: nnfb's callbacks (the run folder's lock and undo, "
                              "the sweep summary) cannot be changed or removed")
        if override.is_delete() and path[:2] != ["sweeper", "params"]:
            raise ConfigError(key, "refused: Hydra's settings cannot be deleted")
        if path[:1] == ["searchpath"]:
            _check_searchpath(key, override.value())
        if path[:1] and path[0] in LOGGING_NODES and not (
                path[-1] in LOG_OVERRIDABLE or path[-2:] == ["root", "handlers"]):
            raise ConfigError(key, "refused: the log goes to nnfb's console and the run "
                              "folder's app.log; allowed: its levels and formats (*.level, "
                              "formatters.*.format); for another destination: nnfb run ... 2>&1 "
                              "| tee FILE")


def _check_searchpath(key, value):
    entries = value if isinstance(value, list) else [value]
    for entry in entries:
        if not (isinstance(entry, str) and entry.startswith("file://")):
            raise ConfigError(key, f"{entry!r} is refused: a search path is a folder, "
                              "file://PATH (pkg:// imports a module)")


@functools.cache
def _shipped(config_name):
    """The callbacks of nnfb's primary config ``config_name``."""
    return OmegaConf.to_container(OmegaConf.load(CONF_DIR / f"{config_name}.yaml").hydra.callbacks)


@functools.cache
def _shipped_handlers():
    """Every log handler of Hydra's own ``hydra/job_logging`` and ``hydra/hydra_logging``
    options, as ``(name, definition)`` pairs."""
    import yaml

    handlers = []
    root = resources.files("hydra.conf") / "hydra"
    for node in LOGGING_NODES:
        for option in (root / node).iterdir():
            if option.name.endswith(".yaml"):
                text = yaml.safe_load(option.read_text()) or {}
                handlers += [(name, h) for name, h in (text.get("handlers") or {}).items()]
    return handlers


def _text(node, key):
    value = node._get_node(key)._value() if key in node else None
    return value if isinstance(value, str) else None


def check_folder_text(key, value, inside=False):
    if value is None:
        return
    if CONTROL.search(value):
        raise ConfigError(key, f"{value!r} is refused: a folder name holds no control "
                          "characters")
    if inside and (value.startswith("/") or ".." in Path(value).parts):
        raise ConfigError(key, f"{value!r} is refused: it must stay inside its folder (a "
                          "relative path without '..')")


def check_composed(hydra):
    """The invariants of a composed ``hydra`` node (see the module's docstring)."""
    config_name = hydra.job.get("config_name") if "job" in hydra else None
    if config_name in PRIMARY_CONFIGS:
        callbacks = OmegaConf.to_container(hydra.callbacks) if "callbacks" in hydra else {}
        shipped = _shipped(config_name)
        if any(callbacks.get(name) != value for name, value in shipped.items()):
            raise ConfigError("hydra.callbacks", "refused: nnfb's callbacks (the run folder's "
                              "lock and undo, the sweep summary) cannot be changed or removed")
        for name, value in callbacks.items():
            target = value.get("_target_", "") if isinstance(value, dict) else ""
            if name not in shipped and str(target).startswith("nnfbctl."):
                raise ConfigError(f"hydra.callbacks.{name}", f"refused: {target} is one of "
                                  "nnfb's callbacks, which run once, as conf/ ships them")
    for node in LOGGING_NODES:
        logging_config = hydra.get(node)
        handlers = logging_config.get("handlers") if isinstance(logging_config, DictConfig) \
            else None
        for name in handlers or {}:
            definition = OmegaConf.to_container(handlers[name], resolve=False)
            if (name, definition) not in _shipped_handlers():
                raise ConfigError(f"hydra.{node}.handlers.{name}", "refused: the log goes to "
                                  "nnfb's console and the run folder's app.log (Hydra's own "
                                  "handlers) only")
    run_dir = _text(hydra.run, "dir") if "run" in hydra else None
    if run_dir is not None and not run_dir.strip():
        raise ConfigError("hydra.run.dir", "refused: empty (name a folder)")
    check_folder_text("hydra.run.dir", run_dir)
    if "sweep" in hydra:
        check_folder_text("hydra.sweep.dir", _text(hydra.sweep, "dir"))
        check_folder_text("hydra.sweep.subdir", _text(hydra.sweep, "subdir"), inside=True)
    check_folder_text("hydra.output_subdir", _text(hydra, "output_subdir"), inside=True)
    name = _text(hydra.job, "name") if "job" in hydra else None
    if name is not None and name != "???" and not JOB_NAME.match(name):
        raise ConfigError("hydra.job.name", f"{name!r} is refused: a job name is a plain name "
                          "(letters, digits, '_', '.', '-')")
