"""Results in a notebook: a run, a sweep's summary and its time series as pandas tables.

    python docs/examples/notebook.py [SWEEP]

Without ``SWEEP`` it first runs a small sweep (two gains, two starts) into a temporary folder.
``tests/test_results.py`` runs this file."""

import subprocess
import sys
import tempfile
from pathlib import Path

import nnfbctl


def main(sweep=None):
    if sweep is None:
        sweep = Path(tempfile.mkdtemp()) / "sweep"
        subprocess.run(["nnfb", "run", "-m", "gains.Kv=10,30", "plant.q0=[0,0],[0.3,-0.2]",
                        "sim.t_final=2", "record.final_window=1", f"hydra.sweep.dir={sweep}"],
                       check=True, capture_output=True)
    # one row per member: the swept keys typed (a list stays a list), the metrics, the folder
    summary = nnfbctl.load_sweep(sweep)
    print(summary[[*summary.attrs["swept"], "rms_e_final", "status"]])

    # one run: its series indexed by t, the config, metrics and units in attrs
    best = summary["rms_e_final"].idxmin()
    run = nnfbctl.load_run(summary.loc[best, "folder"])
    print(f"best member {best}: Kv = {run.attrs['config']['gains']['Kv']}, "
          f"max |e_1| = {run['e_1'].abs().max():.4g} {run.attrs['units']['e_1']}")

    # every member's series as one long table: member, swept keys, t, signals
    series = nnfbctl.load_sweep(sweep, series=True)
    final = series[series["t"] >= series["t"].max() - 1.0]
    print(final.groupby("gains.Kv")["e_1"].apply(lambda e: (e**2).mean() ** 0.5))
    return summary, run, series


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
