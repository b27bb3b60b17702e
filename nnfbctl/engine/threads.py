"""Start JAX's CPU backend with a one-thread pool on one core (``NNFB_XLA_THREADS`` to change).

The closed loop is a long chain of tiny fused kernels; spread over a thread pool, each hand-over
costs more than the kernel (measured on 2 cores: 0.12 s against 0.07 s for the W1 run). XLA sizes
its pool from the CPU affinity at backend start, so the process is pinned to one core (chosen by
pid, so that parallel workers spread) while the backend starts, then released: the pool's
threads stay there, the rest of the process does not. ``NNFB_XLA_CORE`` picks the core (the
batched launcher gives each of its worker processes its own).
"""

import os


def start_cpu_backend():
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
