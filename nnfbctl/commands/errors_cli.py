"""One-line error reports for the command line (the traceback with ``HYDRA_FULL_ERROR=1``)."""

import functools
import os
import re
import sys
import traceback
from pathlib import Path

import yaml
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from omegaconf.errors import (
    ConfigAttributeError,
    ConfigKeyError,
    InterpolationResolutionError,
    OmegaConfBaseException,
)

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.errors import allowed as allowed_names
from nnfbctl.kernel.paths import CONF_DIR, EXPERIMENTS_DIR, display_path
from nnfbctl.record.atomic import WriteError

NOISE = re.compile(r"^\s*(full_key|object_type|reference_type|Config search path|\t|provider=|"
                   r"path=|Set the environment variable)")


def _in_chain(ex, kind, implicit=True):
    """The first exception of type ``kind`` in ``ex`` and the exceptions it was raised from
    (``raise ... from``; with ``implicit``, also those it was raised while handling)."""
    while ex is not None:
        if isinstance(ex, kind):
            return ex
        ex = ex.__cause__ or (ex.__context__ if implicit else None)
    return None


def _io_error(ex):
    io_error = _in_chain(ex, OSError, implicit=False)
    return None if isinstance(io_error, HydraException) else io_error  # a missing config is one


def _io_error_line(ex):
    if isinstance(ex, WriteError):
        return str(ex)
    if ex.filename:
        return f"I/O error on {display_path(ex.filename)}: {ex.strerror or ex}"
    return f"I/O error: {ex}"


def _config_file_option(path):
    """``experiment=NAME`` (or ``GROUP=NAME``) for a config file, else its path."""
    path = Path(path).resolve()
    if path.is_relative_to(EXPERIMENTS_DIR.resolve()):
        return f"experiment={path.stem}"
    if path.is_relative_to(CONF_DIR.resolve()):
        *group, _ = path.relative_to(CONF_DIR.resolve()).parts
        return f"{'/'.join(group)}={path.stem}" if group else path.name
    return str(path)


def malformed_yaml(err):
    mark = err.problem_mark or err.context_mark
    where = _config_file_option(mark.name) if mark else "a config file"
    line = f" at line {mark.line + 1}" if mark else ""
    problem = err.problem or err.context or type(err).__name__
    context = f" ({err.context})" if err.context and err.problem else ""
    return f"{where}: malformed YAML{line}: {problem}{context}"


def interpolation_error(err):
    """An interpolation that cannot be resolved (missing key, missing environment variable,
    recursion, unknown resolver, ...), with the key holding it."""
    raw = err.child_node._value() if err.child_node is not None else None
    reason = str(err).splitlines()[0]
    reason = re.sub(r"^\w+ raised while resolving interpolation: ", "", reason).strip("\"'")
    reason = reason.replace("Recursive interpolation detected", "it refers back to itself")
    reason = reason.replace("Interpolation key", "key")
    return f"{err.full_key}: cannot resolve {raw}: {reason}" if raw else f"{err.full_key}: {reason}"


def _missing_key(ex):
    """The key of a ``key=value`` override of a key that does not exist, and the keys allowed
    there; ``None`` for any other error."""
    if not isinstance(ex, HydraException):
        return None
    key = re.search(r"Could not override '([^']+)'", str(ex))
    cause = ex.__cause__
    if not key or not isinstance(cause, ConfigAttributeError | ConfigKeyError):
        return None
    parent = cause.parent_node
    allowed = [k for k in parent.keys() if k not in ("hydra", "_target_")] if parent else []
    return f"{key.group(1)}: no such key; {allowed_names(allowed)}"


def exit_code(ex):
    """1 for an I/O error, 2 for anything else (a refused config)."""
    return 1 if _in_chain(ex, ConfigError) is None and _io_error(ex) else 2


def one_line(ex):
    config_error = _in_chain(ex, ConfigError)
    if config_error is not None:
        return str(config_error)
    yaml_error = _in_chain(ex, yaml.MarkedYAMLError)
    if yaml_error is not None:
        return malformed_yaml(yaml_error)
    io_error = _io_error(ex)
    if io_error is not None:
        return _io_error_line(io_error)
    if isinstance(ex, MissingConfigException) and ex.options is not None:
        missing = (ex.missing_cfg_file or "").replace("/", "=", 1)
        return f"{missing}: no such option; available: {', '.join(sorted(ex.options))}"
    unparsed = _in_chain(ex, OverrideParseException)
    if unparsed is not None:
        reason = str(unparsed).splitlines()[0].rstrip(";")
        return (f"{unparsed.override}: not an override Hydra can read ({reason}); quote a value "
                "holding { } [ ] , = or spaces")
    missing_key = _missing_key(ex)
    if missing_key:
        return missing_key
    unresolved = _in_chain(ex, InterpolationResolutionError)
    if unresolved is not None and unresolved.full_key:
        return interpolation_error(unresolved)
    text = f"{ex} {ex.__cause__ or ''}"
    bad_value = re.search(r"Error merging override (\S+)\s*\n?(.*)", text)
    if bad_value and ex.__cause__ is not None:
        return f"{bad_value.group(1)}: {str(ex.__cause__).splitlines()[0]}"
    parts = []
    for piece in (ex, ex.__cause__):
        if piece is None:
            continue
        for line in str(piece).splitlines():
            if line.strip() and not NOISE.match(line) and line.strip() not in parts:
                parts.append(line.strip())
    message = "; ".join(parts) or type(ex).__name__
    if not isinstance(ex, HydraException | OmegaConfBaseException | ValueError):
        return f"internal error {type(ex).__name__}: {message} (HYDRA_FULL_ERROR=1 shows where)"
    return message


def full_error_wanted():
    return os.environ.get("HYDRA_FULL_ERROR", "") not in ("", "0")


_on_refusal = []


def on_refusal(cleanup):
    """Call ``cleanup()`` when a command is refused as a whole (``run_folder`` puts the folder
    it claimed back as it found it)."""
    if cleanup not in _on_refusal:
        _on_refusal.append(cleanup)


def run_and_report(func):
    """Replacement for Hydra's reporter: a one-line message and :func:`exit_code`."""
    try:
        return func()
    except Exception as ex:  # noqa: BLE001 - every failure becomes one line
        if _in_chain(ex, KeyboardInterrupt) is not None:  # Ctrl-C broke a library's step
            raise KeyboardInterrupt from ex
        for cleanup in _on_refusal:  # a run or sweep refused as a whole leaves no trace
            cleanup()
        if full_error_wanted():
            raise
        print(f"nnfb: error: {one_line(ex)}", file=sys.stderr)
        sys.exit(exit_code(ex))


def exits_on_error(method):
    """For a method of a Hydra callback, whose exceptions Hydra turns into warnings before going
    on: the command stops with the one-line report and :func:`exit_code` instead."""

    @functools.wraps(method)
    def reporting(*args, **kwargs):
        try:
            return method(*args, **kwargs)
        except Exception as ex:  # noqa: BLE001 - every failure becomes one line
            if full_error_wanted():
                traceback.print_exc()
            else:
                print(f"nnfb: error: {one_line(ex)}", file=sys.stderr)
            sys.exit(exit_code(ex))

    return reporting


def install():
    import hydra._internal.utils as hydra_utils

    hydra_utils.run_and_report = run_and_report
