"""``summary.parquet`` of a sweep: one row per member with its overrides as typed columns, its
metrics, status and folder; written by a Hydra callback at the end of every multirun and read by
``nnfb summary``."""

import json
import logging
import sys
import traceback
from pathlib import Path

import yaml
from hydra.experimental.callback import Callback

from nnfbctl import interrupts
from nnfbctl.errors_cli import full_error_wanted, one_line
from nnfbctl.record.atomic import atomic_path

log = logging.getLogger("nnfb")
SUMMARY = "summary.parquet"


def _flatten(prefix, value, out):
    if isinstance(value, dict):
        for key, item in value.items():
            _flatten(f"{prefix}.{key}" if prefix else key, item, out)
    else:
        out[prefix] = value


def read_overrides(member):
    path = member / ".hydra" / "overrides.yaml"
    if not path.exists():
        return {}
    out = {}
    for item in yaml.safe_load(path.read_text()) or []:
        key, _, value = str(item).partition("=")
        out[key.lstrip("+~")] = yaml.safe_load(value) if value else None
    return out


def members(sweep_dir):
    sweep_dir = Path(sweep_dir)
    found = [p for p in sweep_dir.iterdir() if (p / ".hydra").is_dir()]
    return sorted(found, key=lambda p: (len(p.name), p.name))


def collect(sweep_dir):
    """Rows of the sweep, one dict per member (a member without metrics is ``failed``)."""
    rows = []
    for member in members(sweep_dir):
        row = dict(read_overrides(member))
        metrics_path = member / "metrics.json"
        metrics = json.loads(metrics_path.read_text()) if metrics_path.exists() else {}
        metrics.pop("choices", None)
        flat = {}
        _flatten("", metrics, flat)
        row.update({k: v for k, v in flat.items() if k not in row})
        row["status"] = metrics.get("status", "failed")
        row["folder"] = str(member)
        rows.append(row)
    return rows


def _column_type(values):
    import pyarrow as pa

    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.bool_()
    if present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return pa.float64()
    if present and all(isinstance(v, str) for v in present):
        return pa.string()
    return None


def _floats(values):
    """The numbers as floats (an integer beyond int64 included), or ``None`` if one is beyond
    even a float."""
    try:
        return [None if v is None else float(v) for v in values]
    except OverflowError:
        return None


def to_table(rows):
    import pyarrow as pa

    names = list(dict.fromkeys(k for row in rows for k in row))
    columns = {}
    for name in names:
        values = [row.get(name) for row in rows]
        kind = _column_type(values)
        if kind == pa.float64():
            floats = _floats(values)
            values, kind = (values, None) if floats is None else (floats, kind)
        if kind is None:
            values, kind = [None if v is None else json.dumps(v) for v in values], pa.string()
        columns[name] = pa.array(values, type=kind)
    return pa.table(columns)


def write_summary(sweep_dir):
    import pyarrow.parquet as pq

    rows = collect(sweep_dir)
    if not rows:
        return None, []
    path = Path(sweep_dir) / SUMMARY
    with atomic_path(path) as tmp:
        pq.write_table(to_table(rows), tmp)
    return path, rows


class SweepSummary(Callback):
    """Writes the summary when a multirun ends; exits with 130 (143 after SIGTERM) if the sweep
    was interrupted, else with 1 if a member failed."""

    def on_multirun_end(self, config, **kwargs):
        """Hydra only warns about a callback's exception: here it is an error and exit 1 (or
        the status of a stop signal the sweep got)."""
        try:
            self._summarize(config)
        except Exception as ex:  # noqa: BLE001 - reported as one line
            if full_error_wanted():
                traceback.print_exc()
            print(f"nnfb: error: the sweep summary was not written: {one_line(ex)}",
                  file=sys.stderr)
            sys.exit(interrupts.exit_status() if interrupts.received() else 1)

    def _summarize(self, config):
        path, rows = write_summary(config.hydra.sweep.dir)
        if path is None:
            return
        statuses = [row["status"] for row in rows]
        log.info("sweep summary: %s (%d members: %s)", path, len(rows), ", ".join(
            f"{statuses.count(s)} {s}" for s in dict.fromkeys(statuses)))
        failed, interrupted = statuses.count("failed"), statuses.count("interrupted")
        if failed:
            log.error("%d of %d members failed; see the 'error' column of %s", failed,
                      len(rows), path)
        if interrupted:
            log.warning("interrupted: %d of %d members did not finish (status 'interrupted')",
                        interrupted, len(rows))
        if interrupted or interrupts.received():
            sys.exit(interrupts.exit_status())
        if failed:
            sys.exit(1)
