"""Start JAX's CPU backend for the closed loop: XLA flags, and a one-thread pool on one core.

The closed loop is a long chain of tiny fused kernels, which XLA's CPU runtime by default
dispatches one at a time (~50 ns each, more than their arithmetic). Two settings remove most of
that cost; both are applied only if the backend has not started yet:

- ``xla_cpu_small_while_loop_byte_threshold`` (a backend option) is raised so that XLA compiles
  a whole ``lax.scan`` of integrator steps into a single kernel instead of one per operation
  (measured on W1: 0.070 s -> 0.028 s warm, and compile 1.8 s -> 1.1 s). A loop containing an
  operation that kernel cannot hold (a ``dot``, a library call) falls back to the default.
  The YNNPACK offload of fused loops is turned off: it is such an operation, and it was slower
  for the batched closed loop on its own (7.1-8.4 s against 9.4-9.7 s for 256 members).
- The thread pool: spread over threads, each hand-over costs more than the kernel (0.12 s
  against 0.07 s for W1 on 2 cores). XLA sizes its pool from the CPU affinity at backend start,
  so the process is pinned to one core (chosen by pid, so that parallel workers spread) while the
  backend starts, then released: the pool's threads stay there, the rest of the process does
  not. ``NNFB_XLA_THREADS`` sets the pool size (0 or ``all``: XLA's default) and
  ``NNFB_XLA_CORE`` the core (the batched launcher gives each worker process its own).

A user's own ``XLA_FLAGS`` come first and win: an option they set is not added again.
NumPy's OpenBLAS pool is likewise limited to one thread (``OPENBLAS_NUM_THREADS``) unless set:
its idle threads spin on the cores the simulation runs on, and nnfb's arrays are small.
"""

import os

ENGINE_XLA_FLAGS = {
    "xla_backend_extra_options": "xla_cpu_small_while_loop_byte_threshold=1073741824",
    "xla_cpu_experimental_ynn_fusion_type": "",
}


def add_engine_xla_flags(environ=os.environ):
    user = environ.get("XLA_FLAGS", "")
    added = [f"--{name}={value}" for name, value in ENGINE_XLA_FLAGS.items()
             if f"--{name}=" not in user]
    environ["XLA_FLAGS"] = " ".join([user.strip(), *added]).strip()


def start_cpu_backend():
    add_engine_xla_flags()
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    threads = os.environ.get("NNFB_XLA_THREADS", "1")
    if threads in ("", "0", "all") or not hasattr(os, "sched_setaffinity"):
        return
    full = sorted(os.sched_getaffinity(0))
    count = max(1, min(int(threads), len(full)))
    if count >= len(full):
        return
    start = int(os.environ.get("NNFB_XLA_CORE", os.getpid() * count)) % len(full)
    cores = {full[(start + i) % len(full)] for i in range(count)}
    os.sched_setaffinity(0, cores)
    try:
        import jax

        jax.devices()
    finally:
        os.sched_setaffinity(0, full)
