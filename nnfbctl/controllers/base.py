"""What the tracking controllers share: the error signals of CATALOG's conventions.

``e = qd - q``, ``edot = qd_dot - qdot``, ``r = edot + Lam e`` (002 eq. 3), and the Slotine-Li
signals ``zeta1 = qd'' + Lam edot``, ``zeta2 = qd' + Lam e`` with which the function every
controller of the sources estimates reads ``f = M zeta1 + Vm zeta2 + G + F`` (002 eq. 21).

The contract every controller implements is :class:`nnfbctl.kernel.protocols.Controller`; the laws
on the filtered error derive from :class:`FilteredErrorController`, which logs ``e`` and ``r``.
"""

import functools
import math
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import (
    ConfigError,
    allowed,
    gain_matrix,
    numeric_array,
    require_number,
    show,
)
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.protocols import Controller
from nnfbctl.kernel.pytree import leaf

NO_STATE = leaf(np.zeros(0))


class Errors(NamedTuple):
    e: jnp.ndarray
    edot: jnp.ndarray
    r: jnp.ndarray
    zeta1: jnp.ndarray
    zeta2: jnp.ndarray


def tracking_errors(meas, ref, Lam):
    e = ref.qd - meas.q
    edot = ref.qd_dot - meas.qdot
    return e, edot, edot + mv(Lam, e)


class FilteredErrorController(Controller):
    """A law on the filtered error ``r = edot + Lam e`` (002 eq. 3): holds ``Lam`` and logs
    ``e`` and ``r`` as its tracking signals."""

    def tracking_signals(self, meas, ref):
        e, _, r = tracking_errors(meas, ref, self.Lam)
        return {"e": e, "r": r}


def filtered_errors(meas, ref, Lam):
    e, edot, r = tracking_errors(meas, ref, Lam)
    return Errors(e, edot, r, ref.qd_ddot + mv(Lam, edot), ref.qd_dot + mv(Lam, e))


def largest_over_run(reference, t_final, quantity, per_second=200, at_least=2001):
    """The largest ``quantity(reference(t))`` over ``[0, t_final]``, sampled at ``per_second``
    instants a second (``at_least`` in all): a bound of the reference over the run for a
    theorem's condition (a :meth:`report`). One compiled evaluation, kept for equal references
    (a sweep's members share theirs), so that a report costs a run no eager operations;
    ``quantity`` is a module-level function."""
    samples = max(at_least, math.ceil(per_second * float(t_final)) + 1)
    leaves, treedef = jax.tree_util.tree_flatten(reference)
    key = (quantity, samples, float(t_final), treedef,
           tuple((np.asarray(v).dtype.str, np.shape(v), np.asarray(v).tobytes()) for v in leaves))
    if key not in _largest:
        _largest[key] = float(_largest_compiled(reference, np.float64(t_final), quantity, samples))
    return _largest[key]


_largest = {}


@functools.partial(jax.jit, static_argnums=(2, 3))
def _largest_compiled(reference, t_final, quantity, samples):
    times = jnp.linspace(0.0, t_final, samples)
    return jnp.max(jax.vmap(lambda t: quantity(reference(t)))(times))


def estimate_signals(names, theta):
    """``{<name>_hat: estimate}`` for logging."""
    return {f"{name}_hat": theta[i] for i, name in enumerate(names)}


def parameter_vector(key, value, names):
    """Initial estimates: a scalar for all, or one value per parameter."""
    allowed = f"a number or one value per parameter {list(names)}"
    arr = numeric_array(key, value, allowed=allowed)
    if arr.ndim == 0:
        arr = np.full(len(names), float(arr))
    if arr.shape != (len(names),):
        raise ConfigError(key, f"must be {allowed}, got {show(value)}")
    return leaf(arr)


def nominal_model(model, nominal):
    """The plant's model with the parameters named in ``nominal`` replaced."""
    if not nominal:
        return model
    known = set(model.parameter_names(True))
    values = []
    for name, value in nominal.items():
        key = f"nominal.{name}"
        if name not in known:
            raise ConfigError(key, f"not a parameter of the plant; {allowed(sorted(known))}")
        values.append(require_number(key, value))
    return model.with_parameters(tuple(nominal), values)


def adaptation_gain(key, value, p):
    return leaf(gain_matrix(key, value, p))
