"""``nnfb plot RUN``: static PNG figures of a run in the style of the sources' figures (desired
and actual joint angles, tracking errors, torques, and the learning signals: weight norms,
parameter estimates, PE level, Lyapunov function)."""

import json
from pathlib import Path

import numpy as np

LOG_SCALE = ("lyapunov", "pe_level", "param_error_norm")
TRACKING_ROLES = ("output", "reference", "tracking", "input")


def _joint_columns(table, prefix):
    names = [c for c in table.column_names if c.startswith(prefix + "_") and
             c[len(prefix) + 1:].isdigit()]
    return sorted(names, key=lambda c: int(c.rsplit("_", 1)[1]))


def plot_run(run, out=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pyarrow.parquet as pq

    run = Path(run)
    table = pq.read_table(run / "timeseries.parquet")
    t = table.column("t").to_numpy()
    col = lambda name: table.column(name).to_numpy()
    joints = _joint_columns(table, "q")
    roles = json.loads(table.schema.metadata[b"nnfb.roles"])
    base = {c for c in table.column_names
            if roles.get(c, roles.get(c.rsplit("_", 1)[0])) in TRACKING_ROLES} | {"t"}
    extra = [c for c in table.column_names if c not in base and not c.startswith("nn_output")]
    diagnostic = [c for c in extra if c in LOG_SCALE]
    learning = [c for c in extra if c not in LOG_SCALE]
    panels = 3 + bool(learning) + bool(diagnostic)
    fig, axes = plt.subplots(panels, 1, figsize=(7, 2.3 * panels), sharex=True)
    for i, name in enumerate(joints):
        line, = axes[0].plot(t, col(name), label=f"q{i + 1}")
        axes[0].plot(t, col(f"qd_{i + 1}"), "--", color=line.get_color(), label=f"qd{i + 1}")
    axes[0].set_ylabel("angle")
    axes[0].set_title("desired (dashed) and actual joint angles")
    for i in range(len(joints)):
        axes[1].plot(t, col(f"e_{i + 1}"), label=f"e{i + 1}")
    axes[1].set_ylabel("tracking error")
    for i in range(len(joints)):
        axes[2].plot(t, col(f"tau_{i + 1}"), label=f"tau{i + 1}")
    axes[2].set_ylabel("control input")
    if learning:
        for name in learning:
            axes[3].plot(t, col(name), label=name)
        axes[3].set_ylabel("weights, estimates")
    if diagnostic:
        for name in diagnostic:
            axes[-1].semilogy(t, np.maximum(np.abs(col(name)), 1e-300), label=name)
        axes[-1].set_ylabel("diagnostics")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=4, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    out = Path(out) if out else run / "figure.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
