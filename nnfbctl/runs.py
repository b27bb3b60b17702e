"""Finding and describing run folders (``nnfb ls``, ``show``, ``view``)."""

import json
from pathlib import Path

from nnfbctl.errors import ConfigError
from nnfbctl.paths import RUN_ROOTS


def find_runs(base="."):
    """Run folders (those holding Hydra's ``.hydra``) under ``outputs/`` and ``multirun/``,
    newest first."""
    base = Path(base)
    runs = []
    for root in RUN_ROOTS:
        top = base / root
        if top.is_dir():
            runs.extend(p.parent for p in top.glob("**/.hydra") if p.is_dir())
    return sorted(runs, key=lambda p: (p / ".hydra").stat().st_mtime, reverse=True)


def resolve_run(name=None, base="."):
    if name is None:
        runs = find_runs(base)
        if not runs:
            raise ConfigError("RUN", f"no runs yet under {', '.join(r + '/' for r in RUN_ROOTS)}")
        return runs[0]
    path = Path(name)
    if (path / ".hydra").is_dir() or (path / "metrics.json").exists():
        return path
    matches = [r for r in find_runs(base) if str(r).endswith(str(name).rstrip("/"))]
    if not matches:
        raise ConfigError("RUN", f"no run folder {name!r} (looked in "
                          f"{', '.join(r + '/' for r in RUN_ROOTS)})")
    return matches[0]


def read_metrics(run):
    path = Path(run) / "metrics.json"
    if not path.exists():
        return {}
    return json.loads(path.read_text())
