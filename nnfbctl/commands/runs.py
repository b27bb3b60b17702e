"""Finding and describing run folders and sweeps (``nnfb ls``, ``show``, ``plot``, ``view``).

A run folder holds Hydra's ``.hydra``; a sweep folder holds Hydra's ``multirun.yaml`` (or nnfb's
``summary.parquet``) and its members' run folders.
"""

from pathlib import Path

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.paths import RUN_ROOTS

SWEEP_MARKERS = ("multirun.yaml", "summary.parquet")
MEMBER_LIST = ".nnfb-members"  # folders of the latest sweep, relative to its folder, one a line:
                               # listed when the sweep starts (default subdir), and as each
                               # launch returns


def listed_members(sweep):
    """The member folders the latest sweep in ``sweep`` listed, or ``None`` without a list."""
    listed = Path(sweep) / MEMBER_LIST
    if not listed.exists():
        return None
    names = dict.fromkeys(line for line in listed.read_text(errors="replace").splitlines()
                          if line)
    return [Path(sweep) / name for name in names]


def is_sweep(path):
    path = Path(path)
    return any((path / marker).exists() for marker in SWEEP_MARKERS)


def sweep_of(run):
    """The sweep folder that ``run`` is a member of, or None."""
    return next((parent for parent in Path(run).parents if is_sweep(parent)), None)


def _started(folder):
    marker = folder / ".hydra"
    if not marker.is_dir():
        marker = next((folder / m for m in SWEEP_MARKERS if (folder / m).exists()), folder)
    return marker.stat().st_mtime


def find_runs(base=".", needs=None):
    """Run folders under ``outputs/`` and ``multirun/`` (sweep members included), newest first;
    with ``needs``, only those holding that file."""
    base = Path(base)
    runs = []
    for root in RUN_ROOTS:
        top = base / root
        if top.is_dir():
            runs.extend(p.parent for p in top.glob("**/.hydra") if p.is_dir())
    if needs:
        runs = [r for r in runs if (r / needs).exists()]
    return sorted(runs, key=_started, reverse=True)


def find_entries(base="."):
    """Single runs and sweeps (each sweep once, with its members), newest first: the rows of
    ``nnfb ls``. An entry is ``(folder, members)``, ``members`` None for a single run."""
    singles, sweeps = [], {}
    for run in find_runs(base):
        sweep = sweep_of(run)
        if sweep is None:
            singles.append((run, None))
        else:
            sweeps.setdefault(sweep, []).append(run)
    entries = singles + [(sweep, sorted(runs, key=lambda p: (len(p.name), p.name)))
                         for sweep, runs in sweeps.items()]
    return sorted(entries, key=lambda entry: _started(entry[0]), reverse=True)


def _roots():
    return ", ".join(r + "/" for r in RUN_ROOTS)


def not_a_sweep(path):
    """Refuse a sweep folder where a run folder is wanted, pointing to ``nnfb summary``."""
    if is_sweep(path) and not (Path(path) / ".hydra").is_dir():
        members = sorted((p for p in Path(path).iterdir() if (p / ".hydra").is_dir()),
                         key=lambda p: (len(p.name), p.name))
        example = f" (or give one member, e.g. {members[0]})" if members else ""
        raise ConfigError("RUN", f"{path} is a sweep of {len(members)} members, not a run; see: "
                          f"nnfb summary {path}{example}")
    return path


def resolve_run(name=None, base=".", needs=None):
    """The run folder ``name`` (a path, or the end of one), or by default the latest run that
    holds the file ``needs``."""
    if name is None:
        runs = find_runs(base, needs)
        if not runs:
            what = f"no run with {needs}" if needs and find_runs(base) else "no runs"
            raise ConfigError("RUN", f"{what} yet under {_roots()}")
        return runs[0]
    path = Path(name)
    if (path / ".hydra").is_dir() or (path / "metrics.json").exists():
        return path
    if path.is_dir():
        not_a_sweep(path)
    matches = [r for r in find_runs(base) if str(r).endswith(str(name).rstrip("/"))]
    if not matches:
        raise ConfigError("RUN", f"no run folder {name!r} (looked in {_roots()})")
    return matches[0]


def recording_id(folder):
    """A run's Rerun recording id, unique to its folder: the folder from its run root on
    (``outputs/DATE/TIME``, ``multirun/DATE/TIME/MEMBER``), else its absolute path."""
    folder = Path(folder).resolve()
    parts = folder.parts
    roots = [i for i, part in enumerate(parts) if part in RUN_ROOTS]
    return "/".join(parts[roots[-1]:]) if roots else str(folder)


def read_metrics(run):
    """``metrics.json`` of ``run`` (``{}`` if it has none); a file that is not a JSON object is
    refused naming it (:class:`~nnfbctl.record.read.UnreadableFile`)."""
    from nnfbctl.record.read import read_json_object

    return read_json_object(Path(run) / "metrics.json")
