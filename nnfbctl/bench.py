"""``make bench``: speed report of the engine, every ratio measured in this one run.

W1: twolink + nn, reference lewis, T = 10 s, RK4 dt = 1 ms (the foundation's workload).
Printed: warm simulate time (median), compile time (persistent cache off), cold end-to-end
``nnfb run`` in a fresh process with a warm persistent cache, and the warm time against scipy
``solve_ivp`` (RK45, rtol 1e-8) on the same closed loop.

W2: 1000 runs of W1 with Kv = 5 + 0.045 i (i = 0 ... 999), as the command
``nnfb run -m "gains.Kv=range(5,49.9775,0.045)" record.sinks=[metrics]`` (batched launcher; the
stop is half a step short of 50 because the float 0.045 is a hair under 0.045, so that
``range(5,50,0.045)`` has 1001 members, 50 included): wall time
of the whole command run twice (the first compiles unless the persistent cache holds this
structure already; the second is the everyday case) and the peak of the summed memory of its
processes; against it the per-process path (one ``nnfb run`` per member, what a hand-written
script or Hydra's basic launcher does) timed on 20 members and extrapolated to 1000.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_WARM = 0.05
TARGET_COLD = 3.0
TARGET_W2_SECONDS = 16.0
TARGET_W2_GB = 4.0


def w1_components():
    import jax.numpy as jnp

    from nnfbctl.controllers.nn.lewis_nn import LewisNN
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.references.sinusoid import Sinusoid

    eye = jnp.eye(2)
    return TwoLinkArm.create(), LewisNN.create(20 * eye, 5 * eye), Sinusoid.lewis()


def bench_w1(repeats):
    import numpy as np
    from scipy.integrate import solve_ivp

    from nnfbctl import simulate
    from nnfbctl.engine.adaptive import flat_right_hand_side

    plant, controller, reference = w1_components()
    first = simulate(plant, controller, reference, t_final=10.0, dt=1e-3)
    warm = [simulate(plant, controller, reference, t_final=10.0, dt=1e-3).simulate_seconds
            for _ in range(repeats)]
    f, y0, _ = flat_right_hand_side(plant, controller, reference)
    f(0.0, y0).block_until_ready()
    ivp = []
    for _ in range(3):
        start = time.perf_counter()
        sol = solve_ivp(lambda t, y: np.asarray(f(t, y)), (0.0, 10.0), np.asarray(y0),
                        method="RK45", rtol=1e-8, atol=1e-8)
        ivp.append(time.perf_counter() - start)
    assert sol.success
    return {"compile": first.compile_seconds, "warm": statistics.median(warm),
            "warm_min": min(warm), "solve_ivp": statistics.median(ivp), "nfev": sol.nfev}


def bench_cold(repeats):
    exe = Path(sys.executable).with_name("nnfb")
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats + 1):  # the first fills the persistent cache
            start = time.perf_counter()
            subprocess.run([str(exe), "run", f"hydra.run.dir=out/{i}"], cwd=tmp, check=True,
                           capture_output=True)
            times.append(time.perf_counter() - start)
    return {"cold_first": times[0], "cold": statistics.median(times[1:])}


def _tree_rss_mb(root):
    """Resident memory (MB) of a process and all its descendants, from /proc."""
    children, rss = {}, {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            pid = int(stat.parent.name)
            children.setdefault(int(fields[1]), []).append(pid)
            rss[pid] = int(fields[21]) * os.sysconf("SC_PAGE_SIZE") / 2**20
        except (OSError, IndexError, ValueError):
            continue
    total, todo = 0.0, [root]
    while todo:
        pid = todo.pop()
        total += rss.get(pid, 0.0)
        todo.extend(children.get(pid, []))
    return total


def measured(cmd, cwd):
    """Wall seconds of a command and the peak of the summed resident memory (MB) of its
    process tree (the batched launcher runs worker processes), sampled every 20 ms."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    peak = 0.0
    while proc.poll() is None:
        peak = max(peak, _tree_rss_mb(proc.pid))
        time.sleep(0.02)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {proc.stderr.read().decode()[-500:]}")
    return seconds, peak


def kv_sweep(members):
    """The override sweeping Kv over ``members`` values 5 + i 45 / members (the stop half a step
    short of 50, which a float range would otherwise reach)."""
    step = 45.0 / members
    return f"gains.Kv=range(5,{50 - step / 2:g},{step:g})"


def bench_w2(members, subset):
    exe = str(Path(sys.executable).with_name("nnfb"))
    with tempfile.TemporaryDirectory() as tmp:
        command = [exe, "run", "-m", kv_sweep(members), "record.sinks=[metrics]"]
        first = measured(command, tmp)
        batched = measured(command, tmp)
        start = time.perf_counter()
        for kv in [5 + 45.0 * i / (subset - 1) for i in range(subset)]:
            subprocess.run([exe, "run", f"gains.Kv={kv}", "record.sinks=[metrics]",
                            f"hydra.run.dir=single/{kv}"], cwd=tmp, check=True,
                           capture_output=True)
        per_process = (time.perf_counter() - start) / subset * members
    return {"first": first[0], "batched": batched[0], "peak_mb": max(first[1], batched[1]),
            "per_process": per_process}


def line(name, value, unit="s", target=None, note=""):
    verdict = ""
    if target is not None:
        verdict = f"target <= {target:g} {unit}: " + ("met" if value <= target else "NOT met")
    print(f"  {name:<44} {value:10.4f} {unit:<3} {verdict} {note}".rstrip())


def main(argv=None):
    parser = argparse.ArgumentParser(prog="make bench", description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--members", type=int, default=1000, help="W2 sweep size (1000)")
    parser.add_argument("--subset", type=int, default=20, help="W2 per-process subset (20)")
    parser.add_argument("--skip-w2", action="store_true", help="only W1")
    args = parser.parse_args(argv)
    print("nnfb benchmark (one run; ratios use numbers measured here)")
    print(f"  machine: {os.cpu_count()} CPUs, python {sys.version.split()[0]}")
    w1 = bench_w1(args.repeats)
    cold = bench_cold(3)
    print("W1: twolink + nn, reference lewis, T = 10 s, RK4 dt = 1 ms")
    line("compile (empty persistent cache)", w1["compile"])
    line("warm simulate (median)", w1["warm"], target=TARGET_WARM,
         note=f"(best {w1['warm_min']:.4f} s)")
    line("scipy solve_ivp RK45 rtol 1e-8, same loop", w1["solve_ivp"],
         note=f"({w1['nfev']} evaluations)")
    line("ratio warm / solve_ivp", w1["warm"] / w1["solve_ivp"], unit="x")
    line("cold end-to-end nnfb run, first (fills cache)", cold["cold_first"])
    line("cold end-to-end nnfb run, warm cache (median)", cold["cold"], target=TARGET_COLD)
    if args.skip_w2:
        return 0
    w2 = bench_w2(args.members, args.subset)
    print(f"W2: {args.members} runs of W1, {kv_sweep(args.members)}, record.sinks=[metrics]")
    line("batched sweep, first (compiles if not cached)", w2["first"], target=TARGET_W2_SECONDS)
    line("batched sweep, again (warm cache)", w2["batched"], target=TARGET_W2_SECONDS)
    line("batched sweep, peak memory (all processes)", w2["peak_mb"] / 1024, unit="GB",
         target=TARGET_W2_GB)
    line(f"per-process path ({args.subset} members, extrapolated)", w2["per_process"])
    line("ratio per-process / batched", w2["per_process"] / w2["batched"], unit="x")
    return 0


if __name__ == "__main__":
    import jax

    with tempfile.TemporaryDirectory() as empty_cache:  # this process measures compiling
        jax.config.update("jax_compilation_cache_dir", empty_cache)
        sys.exit(main())
