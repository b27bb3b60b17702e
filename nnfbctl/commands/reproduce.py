"""``nnfb reproduce RUN``: run a folder's saved config again into a new folder and compare.

The saved job config (``RUN/.hydra/config.yaml``, with the overrides that made it) is simulated
as it stands, not recomposed from today's ``conf/``. The metrics (timings excluded) and the time
series of the two folders are compared bit for bit; where they differ the largest absolute
difference of each column is reported. A metric or column that only the new folder has (one
that a later nnfb adds) is listed but is no difference: what the old folder holds is what is
compared. Exit status 0 if identical, 1 if not, 2 if refused.
``reproduction.json`` in the new folder records the comparison.
"""

import argparse
import contextlib
import json
import logging
import math
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.paths import timestamped_folder
from nnfbctl.record.atomic import atomic_path

TIMINGS = ("compile_seconds", "simulate_seconds")
SERIES = "timeseries.parquet"
log = logging.getLogger("nnfb")


@dataclass(frozen=True)
class Tolerance:
    """How close counts as the same: ``|new - old| <= atol + rtol |old|`` (both 0: bit for
    bit, the default)."""

    rtol: float = 0.0
    atol: float = 0.0

    @property
    def exact(self):
        return self.rtol == 0 and self.atol == 0

    def __str__(self):
        return f"rtol={self.rtol:g}, atol={self.atol:g}"


EXACT = Tolerance()


def _is_number(value):
    return isinstance(value, int | float) and not isinstance(value, bool)


def _same(a, b, tolerance=EXACT):
    """Equal bit for bit (JSON's text of a float is exact; NaN equals NaN), or numbers within
    ``tolerance``."""
    if json.dumps(a) == json.dumps(b):
        return True
    return (not tolerance.exact and _is_number(a) and _is_number(b)
            and bool(np.isclose(b, a, rtol=tolerance.rtol, atol=tolerance.atol)))


def compare_metrics(old, new, tolerance=EXACT):
    """``{key: (old value, new value)}`` of the old folder's metrics that differ in the new
    one beyond ``tolerance`` (or are missing there), timings excluded."""
    keys = [k for k in old if k not in TIMINGS]
    return {k: (old.get(k), new.get(k)) for k in keys
            if not _same(old.get(k), new.get(k), tolerance)}


def added_metrics(old, new):
    """The metrics only the new folder has."""
    return [k for k in new if k not in old and k not in TIMINGS]


def compare_series(old_path, new_path, tolerance=EXACT):
    """``{column: max |old - new|}`` of the columns that differ beyond ``tolerance`` (bit for
    bit by default), a note on the old file's columns or rows that the new one lacks, and the
    columns only the new one has."""
    import pyarrow.parquet as pq

    old, new = pq.read_table(old_path), pq.read_table(new_path)
    common = [n for n in old.column_names if n in new.column_names]
    only = sorted(set(old.column_names) - set(new.column_names))
    added = [n for n in new.column_names if n not in old.column_names]
    if old.num_rows != new.num_rows:
        return {}, f"{old.num_rows} rows against {new.num_rows}", added
    differ = {}
    for name in common:
        a, b = (t.column(name).to_numpy() for t in (old, new))
        if a.tobytes() != b.tobytes() and (tolerance.exact or not np.allclose(
                b, a, rtol=tolerance.rtol, atol=tolerance.atol, equal_nan=True)):
            differ[name] = float(np.max(np.abs(a - b)))
    return differ, (f"columns missing in the new file: {', '.join(only)}" if only else None), added


def versions_changed(old_path, new_path):
    """The package versions recorded in the two files, where they differ."""
    import pyarrow.parquet as pq

    old, new = (json.loads((pq.read_schema(p).metadata or {}).get(b"nnfb.versions", b"{}"))
                for p in (old_path, new_path))
    return {k: (old.get(k), new.get(k)) for k in dict.fromkeys([*old, *new])
            if old.get(k) != new.get(k)}


def _difference(key, old, new):
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (old, new))
    return f"{key} {abs(old - new):.3g}" if numbers else f"{key} {old} -> {new}"


def check_readable(run):
    """Refuse ``run`` before anything is simulated if a file to compare against cannot be read
    (a corrupt old series would otherwise fail after the new run was written)."""
    from nnfbctl.commands.runs import read_metrics
    from nnfbctl.record.read import read_parquet

    read_metrics(run)
    if (run / SERIES).exists():
        read_parquet(run / SERIES)
    config = run / ".hydra" / "config.yaml"
    if config.is_symlink() or not config.is_file():
        raise ConfigError("RUN", f"{run}/.hydra/config.yaml is not a regular file")


def batched_member(run):
    """Whether ``run`` is a member of a sweep by the batched launcher: simulated vectorized with
    other members, which a single run reproduces to round-off only."""
    import yaml

    from nnfbctl.commands.runs import sweep_of

    sweep = sweep_of(run)
    if sweep is None or not (sweep / "multirun.yaml").exists():
        return False
    config = yaml.safe_load((sweep / "multirun.yaml").read_text())
    return config["hydra"]["runtime"]["choices"].get("hydra/launcher") == "batched"


def rerun(run, out_dir):
    """Simulate ``run``'s saved job config into ``out_dir`` as a single run does."""
    from omegaconf import OmegaConf

    from nnfbctl.commands.runner import run_experiment
    from nnfbctl.commands.runs import read_metrics

    cfg = OmegaConf.load(run / ".hydra" / "config.yaml")
    handler = logging.FileHandler(out_dir / "app.log", delay=True)  # no folder if refused
    log.addHandler(handler)
    try:
        metrics = run_experiment(cfg, out_dir, choices=read_metrics(run).get("choices"))
    finally:
        log.removeHandler(handler)
        handler.close()
    (out_dir / ".hydra").mkdir(exist_ok=True)
    for name in ("config.yaml", "overrides.yaml"):
        if (run / ".hydra" / name).exists():
            shutil.copy2(run / ".hydra" / name, out_dir / ".hydra" / name)
    return metrics


def main(argv):
    from nnfbctl.commands.runs import resolve_run

    parser = argparse.ArgumentParser(prog="nnfb reproduce", description="run a folder's saved "
                                     "config again into a new folder and compare the results")
    parser.add_argument("run", nargs="?", help="run folder (default: the latest)")
    parser.add_argument("-o", "--output", help="new run folder (default outputs/DATE/TIME)")
    parser.add_argument("--rtol", type=float, default=0.0, help="relative tolerance of the "
                        "comparison (default 0: bit for bit)")
    parser.add_argument("--atol", type=float, default=0.0, help="absolute tolerance (default 0)")
    args = parser.parse_args(argv)
    for key, value in (("--rtol", args.rtol), ("--atol", args.atol)):
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(key, f"must be a finite number >= 0, got {value:g}")
    tolerance = Tolerance(args.rtol, args.atol)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stdout)
    run = resolve_run(args.run, needs=".hydra/config.yaml")
    if not (run / ".hydra" / "config.yaml").exists():
        raise ConfigError("RUN", f"{run} has no saved config (.hydra/config.yaml)")
    check_readable(run)
    out_dir = Path(args.output) if args.output else timestamped_folder()
    with claimed(out_dir):
        return reproduce(run, out_dir, tolerance)


@contextlib.contextmanager
def claimed(out_dir):
    """``out_dir`` locked for this reproduction (two at once would mix their files) and empty;
    on a refusal or failure the folders it created are removed again."""
    from nnfbctl.commands.run_folder import LOCK, FolderLock, missing_dirs, refuse_links

    refuse_links(out_dir, "--output")
    created = missing_dirs(out_dir)
    lock = FolderLock(out_dir, "--output").acquire()
    done = False
    try:
        if any(p.name != LOCK for p in out_dir.iterdir()):
            raise ConfigError("--output", f"{out_dir} exists and is not empty")
        yield
        done = True
    finally:
        lock.release()
        for folder in [] if done else created:
            try:
                folder.rmdir()
            except OSError:  # not empty: the rest is not only this reproduction's
                break


def reproduce(run, out_dir, tolerance=EXACT):
    from nnfbctl.commands.runs import read_metrics

    print(f"reproducing {run}" + ("" if tolerance.exact else f" (within {tolerance})"))
    metrics = rerun(run, out_dir)
    differ = compare_metrics(read_metrics(run), metrics, tolerance)
    same = "identical" if tolerance.exact else f"within {tolerance}"
    print("metrics (timings excluded): " + (same if not differ else
          "differ, by: " + ", ".join(_difference(k, a, b) for k, (a, b) in differ.items())))
    added = added_metrics(read_metrics(run), metrics)
    if added:
        print(f"metrics this version adds (not compared): {', '.join(added)}")
    columns, note = {}, None
    if (run / SERIES).exists() and (out_dir / SERIES).exists():
        columns, note, added = compare_series(run / SERIES, out_dir / SERIES, tolerance)
        findings = [note] if note else []
        if columns:
            findings.append(f"{len(columns)} columns differ, max abs difference: " +
                            ", ".join(f"{name} {diff:.3g}" for name, diff in columns.items()))
        agreed = "identical, bit for bit" if tolerance.exact else f"within {tolerance}"
        print(f"{SERIES}: {'; '.join(findings) or agreed}")
        if added:
            print(f"columns this version adds (not compared): {', '.join(added)}")
        changed = versions_changed(run / SERIES, out_dir / SERIES)
        if changed:
            print("versions differ: " + ", ".join(f"{k} {a} -> {b}"
                                                  for k, (a, b) in changed.items()))
    else:
        print(f"{SERIES}: not compared ({run} has none)")
    identical = not differ and not columns and note is None
    with atomic_path(out_dir / "reproduction.json") as tmp:
        tmp.write_text(json.dumps({"reproduces": str(run), "identical": identical,
                                   "rtol": tolerance.rtol, "atol": tolerance.atol,
                                   "metrics_differ": sorted(differ),
                                   "columns_max_abs_difference": columns}, indent=2) + "\n")
    verdict = ("identical" if tolerance.exact else f"within {tolerance}") if identical else (
        "NOT identical" if tolerance.exact else f"NOT within {tolerance}")
    print(f"{verdict}: {run} and {out_dir}")
    if not identical and tolerance.exact and batched_member(run):
        print(f"({run} is a member of a batched sweep, simulated vectorized with the others: a "
              "single run agrees with it to round-off, not bit for bit: compare with --rtol "
              "1e-9)")
    return 0 if identical else 1
