"""nnfb: neural-network and adaptive feedback control experiments on a JAX closed-loop engine.

The library is usable without Hydra::

    from nnfbctl import simulate
    from nnfbctl.plants.twolink import TwoLinkArm
    from nnfbctl.controllers.lewis_nn import LewisNN
    from nnfbctl.references.sinusoid import Sinusoid

    traj = simulate(TwoLinkArm(), LewisNN.default(n_joints=2), Sinusoid.lewis(), t_final=10.0)
"""

from nnfbctl.engine.threads import start_cpu_backend

start_cpu_backend()

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

from nnfbctl.engine.cache import enable_persistent_cache  # noqa: E402

enable_persistent_cache()

from nnfbctl.engine.simulate import Trajectory, simulate, simulate_batch  # noqa: E402

__all__ = ["Trajectory", "simulate", "simulate_batch"]
__version__ = "0.1.0"
