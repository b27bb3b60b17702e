"""What the tracking controllers share: the error signals of CATALOG's conventions.

``e = qd - q``, ``edot = qd_dot - qdot``, ``r = edot + Lam e`` (002 eq. 3).

A controller is a pytree with ``Lam`` (every tracking controller defines its filtered error),
``initial_state()`` returning its ODE state (adaptive weights, estimates; an empty array when it
has none) and ``control(t, meas, ref, z) -> (tau, zdot, signals)`` where ``signals`` maps names of
the controller's own quantities (weight norms, ``<name>_hat`` estimates) to scalars or vectors.
"""

import jax.numpy as jnp

from nnfbctl.linalg import mv

NO_STATE = jnp.zeros(0)


def tracking_errors(meas, ref, Lam):
    e = ref.qd - meas.q
    edot = ref.qd_dot - meas.qdot
    return e, edot, edot + mv(Lam, e)
