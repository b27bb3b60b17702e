"""``nnfb summary``: a sweep's summary as a table, sorted by a metric, and a plot of a metric
against a swept key (one line per combination of the other swept keys)."""

import math
from pathlib import Path

from nnfbctl.errors import ConfigError
from nnfbctl.sweep.summary import SUMMARY, members, write_summary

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


def load(sweep):
    """The summary table as a list of dicts (rebuilt from the member folders when missing)."""
    import pyarrow.parquet as pq

    path = sweep / SUMMARY
    if not path.exists():
        write_summary(sweep)
    return pq.read_table(path).to_pylist()


def swept_keys(rows):
    from nnfbctl.sweep.summary import read_overrides

    keys = []
    for row in rows:
        for key in read_overrides(Path(row["folder"])):
            if key not in keys and len({str(r.get(key)) for r in rows}) > 1:
                keys.append(key)
    return keys


def _sort_key(metric, descending):
    def key(row):
        value = row.get(metric)
        missing = value is None or (isinstance(value, float) and math.isnan(value))
        if missing:
            return (1, 0)
        return (0, -value if descending and isinstance(value, int | float) else value)
    return key


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.4g}"
    return "-" if value is None else str(value)


def default_metrics(rows):
    """Status, errors, and the final estimates where the members have them."""
    estimates = sorted({k for row in rows for k in row
                        if k.startswith("final_") and k.endswith("_hat")})
    return (*DEFAULT_METRICS, *estimates)


def table(rows, sort=None, descending=False, metrics=None):
    keys = swept_keys(rows)
    metrics = metrics or default_metrics(rows)
    if sort:
        if not any(sort in row for row in rows):
            available = sorted({k for row in rows for k, v in row.items()
                                if isinstance(v, int | float)})
            raise ConfigError("--sort", f"no metric {sort!r}; available: {', '.join(available)}")
        rows = sorted(rows, key=_sort_key(sort, descending))
    columns = ["#", *keys, *dict.fromkeys([*metrics, *([sort] if sort else [])])]
    body = [[str(i), *(_fmt(row.get(c)) for c in columns[1:])]
            for i, row in enumerate(rows)]
    widths = [max(len(c), *(len(r[j]) for r in body)) for j, c in enumerate(columns)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(columns, widths)).rstrip()]
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths)).rstrip() for r in body]
    return "\n".join(lines)


def plot(rows, metric, x, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not any(x in row for row in rows):
        raise ConfigError("--x", f"{x!r} is not a swept key; swept: {', '.join(swept_keys(rows))}")
    if not any(isinstance(row.get(metric), int | float) for row in rows):
        raise ConfigError("--plot", f"no numeric metric {metric!r} in the summary")
    others = [k for k in swept_keys(rows) if k != x]
    groups = {}
    for row in rows:
        if isinstance(row.get(metric), int | float) and row.get(x) is not None:
            label = ", ".join(f"{k}={_fmt(row.get(k))}" for k in others) or metric
            groups.setdefault(label, []).append((row[x], row[metric]))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for label, points in groups.items():
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], marker="o", label=label)
    ax.set_xlabel(x)
    ax.set_ylabel(metric)
    ax.grid(True, alpha=0.3)
    if len(groups) > 1 or others:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
