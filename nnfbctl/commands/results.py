"""Run and sweep folders as pandas DataFrames: the table layer of ``nnfb summary``, ``nnfb ls``
and ``nnfb plot``.

    import nnfbctl

    run = nnfbctl.load_run("outputs/2026-12-13/19-16-30-906359")
    run["e_1"]                      # indexed by t
    run.attrs["metrics"]["rms_e"]   # also: config, status, overrides, versions, folder

    sweep = nnfbctl.load_sweep("multirun/2026-12-13/19-16-33-308439")
    sweep.sort_values("rms_e_final")[["controller", "gains.Kv", "rms_e_final", "folder"]]

pandas is imported inside the functions, so that ``import nnfbctl`` does not pay for it.
"""

import json
import math
from pathlib import Path

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.record.read import read_override_list, split_override

TIMESERIES = "timeseries.parquet"
UNREADABLE = "unreadable"  # the status of a folder whose files cannot be read


def _yaml_load(text):
    import yaml

    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def _config_text(text):
    """The config of a run's metadata: JSON (YAML in folders written before)."""
    try:
        return json.loads(text)
    except ValueError:
        return _yaml_load(text)


def _hydra_config(run):
    """``.hydra/config.yaml`` with its interpolations (``${sim.seed}``) resolved."""
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from nnfbctl.record.read import UnreadableFile

    path = Path(run) / ".hydra" / "config.yaml"
    if not path.exists():
        return {}
    try:
        return OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    except (OmegaConfBaseException, ValueError, OSError) as ex:
        raise UnreadableFile(path, str(ex).strip().splitlines()[0]) from None


def load_run(run, require_series=False):
    """The time series of a run folder as a DataFrame indexed by ``t`` (the columns of
    ``timeseries.parquet``). ``attrs``: ``config`` (the resolved config as a dict), ``metrics``
    (``metrics.json``), ``status``, ``overrides`` (as given on the command line), ``versions``,
    ``roles`` (each signal's role: output, reference, tracking, input, controller, diagnostic),
    ``units`` (each column's unit, ``{}`` for a run written before units were recorded),
    ``folder``, and ``series``: ``False`` for a folder without ``timeseries.parquet`` (a sweep
    member that kept ``record.sinks=[metrics]``, or one that failed), whose frame is empty and
    whose ``attrs`` hold its metrics, config and overrides; with ``require_series`` such a
    folder is refused."""
    from nnfbctl.record.read import UnreadableFile, json_field, read_parquet

    run = Path(run)
    path = run / TIMESERIES
    if not path.exists():
        if require_series or not (run / "metrics.json").exists():
            raise ConfigError("RUN", f"{run} has no {TIMESERIES} (was 'parquet' in "
                              "record.sinks?)")
        return metrics_only(run)
    table = read_parquet(path)
    if "t" not in table.column_names:
        raise UnreadableFile(path, "no column t")
    meta = table.schema.metadata or {}
    frame = table.to_pandas().set_index("t")
    metrics = _read_json(run / "metrics.json")
    try:
        config = meta.get(b"nnfb.config")
        config = _config_text(config.decode()) if config else _hydra_config(run)
        status = metrics.get("status") or meta.get(b"nnfb.status", b"").decode() or None
    except (ValueError, UnicodeDecodeError) as ex:  # yaml's errors are ValueErrors too
        raise UnreadableFile(path, f"its metadata cannot be read ({type(ex).__name__})") from None
    frame.attrs.update(
        config=config if isinstance(config, dict) else {},
        metrics=metrics,
        status=status,
        overrides=read_override_list(run),
        versions=json_field(path, meta.get(b"nnfb.versions"), {}),
        roles=json_field(path, meta.get(b"nnfb.roles"), {}),
        units=json_field(path, meta.get(b"nnfb.units"), {}),
        folder=str(run),
        series=True,
    )
    return frame


def metrics_only(run):
    """The frame of a folder that kept no time series: empty, its ``attrs`` as
    :func:`load_run` gives them (no versions, roles or units: those come with the series)."""
    import pandas as pd

    metrics = _read_json(run / "metrics.json")
    frame = pd.DataFrame(index=pd.Index([], name="t", dtype=float))
    frame.attrs.update(config=_hydra_config(run), metrics=metrics,
                       status=metrics.get("status"), overrides=read_override_list(run),
                       versions={}, roles={}, units={}, folder=str(run), series=False)
    return frame


def load_sweep(sweep, series=False):
    """A sweep's ``summary.parquet`` (rebuilt in memory from the member folders if it is
    missing) as a DataFrame, one row per member, indexed by the member's number: its overrides
    as typed columns, its metrics, ``status``, ``error`` (failed members) and ``folder`` (the
    member's folder under ``sweep`` as given). ``attrs``: ``sweep``, ``overrides`` (the
    overridden keys) and ``swept`` (those whose value differs between members).

    With ``series=True``: the members' time series as one long table, a row per member and
    sample: ``member``, the swept keys (typed, as in the summary), ``t`` and the series'
    columns (a column a member does not log is missing there); ``attrs`` as above, with
    ``without_series``, the members that kept none."""
    frame = _load_summary(sweep)
    return _long_series(frame) if series else frame


def _long_series(summary):
    import pandas as pd

    parts, without = [], []
    for member, row in summary.iterrows():
        run = load_run(row["folder"]) if "folder" in row else None
        if run is None or not run.attrs["series"]:
            without.append(int(member))
            continue
        part = run.reset_index()
        keys = {key: row[key] for key in summary.attrs["swept"]}
        part.insert(0, "member", int(member))
        for position, (key, value) in enumerate(keys.items(), start=1):
            part.insert(position, key, [value] * len(part))
        parts.append(part)
    long = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(
        columns=["member", *summary.attrs["swept"], "t"])
    long.attrs.update(summary.attrs, without_series=without)
    return long


def _load_summary(sweep):
    from nnfbctl.commands.sweep.summary import SUMMARY, collect, members, to_table
    from nnfbctl.record.read import read_parquet

    sweep = Path(sweep)
    path = sweep / SUMMARY
    frame = (read_parquet(path) if path.exists() else to_table(collect(members(sweep))))
    frame = frame.to_pandas()
    if "member" in frame and frame["member"].notna().all():
        frame = frame.set_index(frame.pop("member").astype(int))
    frame.index.name = "member"
    overrides = []
    if "folder" in frame:
        frame["folder"] = [str(sweep / Path(folder).name) for folder in frame["folder"]]
        for folder in frame["folder"]:
            keys = (split_override(item)[0] for item in read_override_list(folder))
            overrides.extend(k for k in keys if k not in overrides)
    overrides = [k for k in overrides if k in frame]
    frame.attrs.update(sweep=str(sweep), overrides=overrides,
                       swept=[k for k in overrides if frame[k].astype(str).nunique() > 1])
    return frame


def load_runs(runs):
    """One row per run folder: ``folder``, ``plant``, ``controller`` (the config choices) and
    the run's metrics; ``status`` is ``no metrics`` where there are none (``unreadable`` where
    ``metrics.json`` cannot be read)."""
    import pandas as pd

    return pd.DataFrame(run_rows(runs))


def run_rows(runs):
    """The rows of :func:`load_runs` as dicts (``nnfb ls``, which does not import pandas)."""
    from nnfbctl.record.read import UnreadableFile

    rows = []
    for run in runs:
        try:
            metrics = _read_json(Path(run) / "metrics.json")
        except UnreadableFile:
            metrics = {"status": UNREADABLE}
        choices = metrics.pop("choices", {}) or {}
        choices = choices if isinstance(choices, dict) else {}
        rows.append({"folder": str(run), "plant": choices.get("plant"),
                     "controller": choices.get("controller"),
                     **metrics, "status": metrics.get("status", "no metrics")})
    return rows


def _read_json(path):
    from nnfbctl.record.read import read_json_object

    return read_json_object(path)


def format_value(value):
    """A table cell: floats to 4 significant digits, missing values as ``-``."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def text_table(frame, columns, index=None):
    """``columns`` of ``frame`` as aligned text; ``index`` names a first column holding the
    frame's index (the member numbers of a sweep)."""
    header = [*([index] if index else []), *columns]
    rows = frame if isinstance(frame, list) else frame.to_dict("records")  # or a list of dicts
    numbers = range(len(rows)) if isinstance(frame, list) else frame.index
    body = [[*([str(i)] if index else []), *(format_value(row.get(c)) for c in columns)]
            for i, row in zip(numbers, rows)]
    widths = [max(len(h), *(len(r[j]) for r in body)) if body else len(h)
              for j, h in enumerate(header)]
    lines = [header, *body]
    return "\n".join("  ".join(v.ljust(w) for v, w in zip(line, widths)).rstrip()
                     for line in lines)
