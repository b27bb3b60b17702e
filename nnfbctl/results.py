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

from nnfbctl.errors import ConfigError

TIMESERIES = "timeseries.parquet"


def _yaml_load(text):
    import yaml

    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def read_override_list(run):
    """The run's command-line overrides as written (``["gains.Kv=30", ...]``)."""
    path = Path(run) / ".hydra" / "overrides.yaml"
    return [str(item) for item in _yaml_load(path.read_text()) or []] if path.exists() else []


def split_override(item):
    """``"+gains.Kv=30"`` -> ``("gains.Kv", "30")``."""
    key, _, value = item.partition("=")
    return key.lstrip("+~"), value


def _hydra_config(run):
    """``.hydra/config.yaml`` with its interpolations (``${sim.seed}``) resolved."""
    from omegaconf import OmegaConf

    path = Path(run) / ".hydra" / "config.yaml"
    if not path.exists():
        return {}
    return OmegaConf.to_container(OmegaConf.load(path), resolve=True)


def load_run(run):
    """The time series of a run folder as a DataFrame indexed by ``t`` (the columns of
    ``timeseries.parquet``). ``attrs``: ``config`` (the resolved config as a dict), ``metrics``
    (``metrics.json``), ``status``, ``overrides`` (as given on the command line), ``versions``,
    ``roles`` (each signal's role: output, reference, tracking, input, controller, diagnostic),
    ``folder``."""
    import pyarrow.parquet as pq

    run = Path(run)
    path = run / TIMESERIES
    if not path.exists():
        raise ConfigError("RUN", f"{run} has no {TIMESERIES} (was 'parquet' in record.sinks?)")
    table = pq.read_table(path)
    meta = table.schema.metadata or {}
    frame = table.to_pandas().set_index("t")
    metrics = _read_json(run / "metrics.json")
    config = meta.get(b"nnfb.config")
    frame.attrs.update(
        config=_yaml_load(config.decode()) if config else _hydra_config(run),
        metrics=metrics,
        status=metrics.get("status") or meta.get(b"nnfb.status", b"").decode() or None,
        overrides=read_override_list(run),
        versions=json.loads(meta.get(b"nnfb.versions", b"{}")),
        roles=json.loads(meta.get(b"nnfb.roles", b"{}")),
        folder=str(run),
    )
    return frame


def load_sweep(sweep):
    """A sweep's ``summary.parquet`` (rebuilt in memory from the member folders if it is
    missing) as a DataFrame, one row per member, indexed by the member's number: its overrides
    as typed columns, its metrics, ``status``, ``error`` (failed members) and ``folder`` (the
    member's folder under ``sweep`` as given). ``attrs``: ``sweep``, ``overrides`` (the
    overridden keys) and ``swept`` (those whose value differs between members)."""
    import pyarrow.parquet as pq

    from nnfbctl.sweep.summary import SUMMARY, collect, members, to_table

    sweep = Path(sweep)
    path = sweep / SUMMARY
    frame = (pq.read_table(path) if path.exists() else to_table(collect(members(sweep))))
    frame = frame.to_pandas()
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
    """One row per run folder (for ``nnfb ls``): ``folder``, ``plant``, ``controller`` (the
    config choices) and the run's metrics; ``status`` is ``no metrics`` where there are none."""
    import pandas as pd

    rows = []
    for run in runs:
        metrics = _read_json(Path(run) / "metrics.json")
        choices = metrics.pop("choices", {}) or {}
        rows.append({"folder": str(run), "plant": choices.get("plant"),
                     "controller": choices.get("controller"),
                     **metrics, "status": metrics.get("status", "no metrics")})
    return pd.DataFrame(rows)


def _read_json(path):
    return json.loads(path.read_text()) if path.exists() else {}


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
    body = [[*([str(i)] if index else []), *(format_value(row[c]) for c in columns)]
            for i, row in zip(frame.index, frame.to_dict("records"))]
    widths = [max(len(h), *(len(r[j]) for r in body)) if body else len(h)
              for j, h in enumerate(header)]
    lines = [header, *body]
    return "\n".join("  ".join(v.ljust(w) for v, w in zip(line, widths)).rstrip()
                     for line in lines)
