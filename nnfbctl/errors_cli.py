"""One-line error reports for the command line (the traceback with ``HYDRA_FULL_ERROR=1``)."""

import os
import re
import sys

from hydra.errors import HydraException, MissingConfigException
from omegaconf.errors import OmegaConfBaseException

from nnfbctl.errors import ConfigError

NOISE = re.compile(r"^\s*(full_key|object_type|reference_type|Config search path|\t|provider=|"
                   r"path=|Set the environment variable)")


def _innermost_config_error(ex):
    while ex is not None:
        if isinstance(ex, ConfigError):
            return ex
        ex = ex.__cause__ or ex.__context__
    return None


def one_line(ex):
    config_error = _innermost_config_error(ex)
    if config_error is not None:
        return str(config_error)
    if isinstance(ex, MissingConfigException) and ex.options is not None:
        missing = (ex.missing_cfg_file or "").replace("/", "=", 1)
        return f"{missing}: no such option; available: {', '.join(sorted(ex.options))}"
    text = f"{ex} {ex.__cause__ or ''}"
    missing_key = re.search(r"Could not override '([^']+)'", text)
    if missing_key:
        return (f"{missing_key.group(1)}: no such key (nnfb run --cfg job shows the keys; "
                f"+{missing_key.group(1)}=... adds one)")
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


def run_and_report(func):
    """Replacement for Hydra's reporter: a one-line message and exit code 2."""
    try:
        return func()
    except Exception as ex:  # noqa: BLE001 - every failure becomes one line
        if full_error_wanted():
            raise
        print(f"nnfb: error: {one_line(ex)}", file=sys.stderr)
        sys.exit(2)


def install():
    import hydra._internal.utils as hydra_utils

    hydra_utils.run_and_report = run_and_report
