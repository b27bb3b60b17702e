"""Where the suite's time goes: a pytest plugin that records, per test, its wall seconds and
JAX's compilation events in this process (tracing, lowering, XLA backend compile: count and
seconds), Hydra's compositions (count and seconds) and the subprocesses it started. Enabled
by ``NNFB_COMPILE_PROFILE=FOLDER`` (see ``conftest.py``); each worker writes
``FOLDER/compiles-WORKER.json``, and

    python tests/compile_profile.py FOLDER

prints the totals and the heaviest files and tests (the profile in docs/design.md)."""

import collections
import json
import os
import subprocess
import sys
import time
from pathlib import Path

EVENTS = {"/jax/core/compile/backend_compile_duration": "xla",
          "/jax/core/compile/jaxpr_to_mlir_module_duration": "lower",
          "/jax/core/compile/jaxpr_trace_duration": "trace"}


class CompileProfile:
    def __init__(self, folder):
        self.folder = Path(folder)
        self.current = "<collection>"
        self.tests = collections.defaultdict(collections.Counter)

    def listen(self, event, duration, **_):
        if event in EVENTS:
            self.tests[self.current][EVENTS[event]] += duration
            self.tests[self.current][f"{EVENTS[event]}_count"] += 1

    def pytest_configure(self, config):
        import jax.monitoring

        jax.monitoring.register_event_duration_secs_listener(self.listen)
        started = subprocess.Popen.__init__

        def counted(popen, *args, **kwargs):
            self.tests[self.current]["subprocesses"] += 1
            started(popen, *args, **kwargs)

        subprocess.Popen.__init__ = counted

        from hydra._internal.hydra import Hydra

        compose_config = Hydra.compose_config

        def timed(hydra, *args, **kwargs):
            start = time.perf_counter()
            try:
                return compose_config(hydra, *args, **kwargs)
            finally:
                self.tests[self.current]["compose"] += time.perf_counter() - start
                self.tests[self.current]["compose_count"] += 1

        Hydra.compose_config = timed

    def pytest_runtest_protocol(self, item, nextitem):
        self.current = item.nodeid
        self.tests[item.nodeid]["start"] = time.perf_counter()

    def pytest_runtest_logfinish(self, nodeid, location):
        counter = self.tests[nodeid]
        counter["wall"] += time.perf_counter() - counter.pop("start", time.perf_counter())

    def pytest_unconfigure(self, config):
        self.folder.mkdir(parents=True, exist_ok=True)
        worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
        (self.folder / f"compiles-{worker}.json").write_text(
            json.dumps({test: dict(c) for test, c in self.tests.items()}))


def report(folder, top=25):
    tests = {}
    for path in sorted(Path(folder).glob("compiles-*.json")):
        tests.update(json.loads(path.read_text()))
    keys = ("wall", "xla", "xla_count", "lower", "trace", "compose", "compose_count",
            "subprocesses")
    files = collections.defaultdict(collections.Counter)
    for test, counter in tests.items():
        files[test.split("::")[0]].update({k: counter.get(k, 0) for k in keys} | {"tests": 1})
    total = collections.Counter()
    for counter in files.values():
        total.update(counter)
    print("totals: " + ", ".join(f"{k} {total[k]:.0f}" for k in ("tests", *keys)))
    print(f"{'wall s':>8} {'xla s':>7} {'xla n':>6} {'lower':>6} {'trace':>6} {'comp s':>6} "
          f"{'comp n':>6} {'procs':>5} {'tests':>5}  file")
    for name, c in sorted(files.items(), key=lambda kv: -kv[1]["wall"]):
        print(f"{c['wall']:8.1f} {c['xla']:7.1f} {c['xla_count']:6.0f} {c['lower']:6.1f} "
              f"{c['trace']:6.1f} {c['compose']:6.1f} {c['compose_count']:6.0f} "
              f"{c['subprocesses']:5.0f} {c['tests']:5.0f}  {name}")
    print(f"\nheaviest {top} tests:")
    for test, c in sorted(tests.items(), key=lambda kv: -kv[1].get("wall", 0))[:top]:
        print(f"{c.get('wall', 0):8.1f} {c.get('xla', 0):7.1f} {c.get('xla_count', 0):6.0f} "
              f"{c.get('subprocesses', 0):5.0f}  {test}")


if __name__ == "__main__":
    report(sys.argv[1])
