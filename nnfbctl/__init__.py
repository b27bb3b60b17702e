"""nnfb: neural-network and adaptive feedback control experiments on a JAX closed-loop engine.

The library is usable without Hydra::

    import jax.numpy as jnp

    from nnfbctl import simulate
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.controllers.nn.lewis_nn import LewisNN
    from nnfbctl.references.sinusoid import Sinusoid

    eye = jnp.eye(2)
    nn = LewisNN.create(Kv=20 * eye, Lam=5 * eye)
    traj = simulate(TwoLinkArm.create(), nn, Sinusoid.lewis(), t_final=10.0)
    traj["e"]  # (samples, 2) tracking error
    traj.to_pandas()  # the same as a DataFrame indexed by t

Run and sweep folders as DataFrames: ``nnfbctl.load_run(RUN)``, ``nnfbctl.load_sweep(SWEEP)``.
"""

import os

# ``nnfb list``, ``ls``, ``show`` and ``--help`` read files and print: they do not start JAX
# (over a second); the command sets this for them before it imports the package
if os.environ.get("_NNFB_WITHOUT_ENGINE") != "1":
    from nnfbctl.engine.threads import start_cpu_backend

    start_cpu_backend()

    import jax

    jax.config.update("jax_enable_x64", True)

    from nnfbctl.engine.cache import enable_persistent_cache

    enable_persistent_cache()

    from nnfbctl.commands.results import load_run, load_sweep
    from nnfbctl.engine.simulate import Trajectory, simulate, simulate_batch

__all__ = ["Trajectory", "load_run", "load_sweep", "simulate", "simulate_batch"]
__version__ = "0.1.0"
