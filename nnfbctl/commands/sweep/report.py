"""``nnfb summary``: a sweep's summary (:func:`nnfbctl.commands.results.load_sweep`) as a table,
sorted by a metric, and a plot of a metric against a swept key (one line per combination of the
other swept keys). Members keep their numbers when sorted; failed members show their error."""

from pathlib import Path

from nnfbctl.commands.sweep.summary import SUMMARY, members
from nnfbctl.kernel.errors import ConfigError

DEFAULT_METRICS = ("status", "rms_e", "rms_e_final")


def find_sweeps(base="."):
    top = Path(base) / "multirun"
    if not top.is_dir():
        return []
    sweeps = {p.parent for p in top.glob("**/.hydra") if p.is_dir()}
    sweeps = {s for s in sweeps if not (s / ".hydra").is_dir()} | {
        p.parent for p in top.glob(f"**/{SUMMARY}")}
    return sorted(sweeps, key=lambda p: p.stat().st_mtime, reverse=True)


def resolve_sweep(name=None):
    if name is None:
        sweeps = find_sweeps()
        if not sweeps:
            raise ConfigError("SWEEP", "no sweeps yet under multirun/ (nnfb run -m ...)")
        return sweeps[0]
    path = Path(name)
    if path.is_dir() and ((path / SUMMARY).exists() or members(path)):
        return path
    raise ConfigError("SWEEP", f"no sweep folder {name!r}")


def _numeric(frame, column):
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    return is_numeric_dtype(frame[column]) and not is_bool_dtype(frame[column])


def check_arguments(frame, sort=None, metrics=None, plot=None, x=None):
    """Refuse a bad ``--sort``, ``--metrics``, ``--plot`` or ``--x`` before anything is shown."""
    columns = list(frame.columns)
    numeric = [c for c in columns if _numeric(frame, c)]
    swept = ", ".join(frame.attrs.get("swept", [])) or "none"
    if sort and sort not in columns:
        raise ConfigError("--sort", f"no metric {sort!r}; available: {', '.join(numeric)}")
    unknown = [m for m in metrics or () if m not in columns]
    if unknown:
        raise ConfigError("--metrics", f"no column {unknown[0]!r}; available: "
                          f"{', '.join(columns)}")
    if x and not plot:
        raise ConfigError("--x", "is the horizontal axis of --plot METRIC; give --plot too")
    if plot:
        if not x:
            raise ConfigError("--plot", f"needs --x KEY when other than one key is swept "
                              f"(swept: {swept})")
        if x not in columns:
            raise ConfigError("--x", f"{x!r} is not a swept key; swept: {swept}")
        if plot not in numeric or frame[plot].isna().all():
            raise ConfigError("--plot", f"no numeric metric {plot!r} in the summary; "
                              f"available: {', '.join(numeric)}")


def default_metrics(frame):
    """Status, errors, and the final estimates where the members have them."""
    estimates = sorted(c for c in frame.columns if c.startswith("final_") and c.endswith("_hat"))
    return (*DEFAULT_METRICS, *estimates)


def table(frame, sort=None, descending=False, metrics=None):
    """The members as text: ``#`` (the member's number, kept when sorted), the swept keys, the
    metrics, the sort metric, the folder, and the error of failed members if any failed."""
    from nnfbctl.commands.results import text_table

    metrics = metrics or default_metrics(frame)
    if sort:
        frame = frame.sort_values(sort, ascending=not descending, na_position="last",
                                  kind="stable")
    failed = "error" in frame and frame["error"].notna().any()
    columns = dict.fromkeys([*frame.attrs.get("swept", []), *metrics, *([sort] if sort else []),
                             "folder", *(["error"] if failed else [])])
    return text_table(frame, [c for c in columns if c in frame], index="#")


def default_x(frame, x):
    """``x``, or the swept key when exactly one is swept."""
    swept = frame.attrs.get("swept", [])
    return x if x or len(swept) != 1 else swept[0]


METRIC_SIGNALS = (("rms_e", "e"), ("max_abs_e", "e"), ("max_r_norm", "r"), ("rms_tau", None))


def metric_unit(frame, metric):
    """The unit of ``metric`` from a member's time series (an error metric in the tracked
    output's unit, ``rms_tau`` in the input's), or ``None``."""
    import json

    import pyarrow.parquet as pq

    signal = next((s for prefix, s in METRIC_SIGNALS if metric.startswith(prefix)), False)
    if signal is False:
        return None
    for folder in frame.get("folder", []):
        path = Path(folder) / "timeseries.parquet"
        if not path.exists():
            continue
        try:
            meta = pq.read_schema(path).metadata or {}
            units = json.loads(meta.get(b"nnfb.units", b"{}"))
            roles = json.loads(meta.get(b"nnfb.roles", b"{}"))
        except (OSError, ValueError):
            continue
        if signal is None:
            signal = next((n for n, r in roles.items() if r == "input"), None)
        return units.get(f"{signal}_1", units.get(signal)) if signal else None
    return None


def plot(frame, metric, x, out):
    """A PNG of ``metric`` against ``x``, one line per combination of the other swept keys,
    titled with the sweep, the metric's unit on its axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from nnfbctl.commands.results import format_value
    from nnfbctl.record.figures import save

    others = [k for k in frame.attrs.get("swept", []) if k != x]
    valid = frame[frame[metric].notna() & frame[x].notna()]
    groups = {}
    for row in valid.to_dict("records"):
        label = ", ".join(f"{k}={format_value(row[k])}" for k in others) or metric
        groups.setdefault(label, []).append((row[x], row[metric]))
    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    for label, points in groups.items():
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], marker="o", label=label)
    unit = metric_unit(frame, metric)
    ax.set_xlabel(x)
    ax.set_ylabel(f"{metric} [{unit}]" if unit else metric)
    ax.set_title(f"sweep {frame.attrs.get('sweep', '')}: {metric} against {x} "
                 f"({len(valid)} members)", fontsize=9)
    ax.grid(True, alpha=0.3)
    if len(groups) > 1 or others:
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1), borderaxespad=0)
    return save(fig, out, dpi=120)
