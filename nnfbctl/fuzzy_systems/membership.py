"""Membership functions of one input's fuzzy sets, on parameter arrays of shape
``(inputs, sets)`` evaluated at ``z`` of shape ``(inputs,)``.

* ``gaussian`` (001, "Fuzzy logic controllers"): ``mu = exp(-a^2 (z - b)^2)``, centre ``b``,
  width ``1 / |a|``;
* ``elastic`` (000 and 001, "Elastic fuzzy logic", after Werbos):
  ``mu = [cos^2(a (z - b)) / (1 + a^2 (z - b)^2)]^(c^2)``, centre ``b``, width ``1 / |a|``,
  elasticity ``c`` (the power weighs the input's importance in the rules);
* ``bell`` (the generalized bell of ANFIS, Jang 1993; 004):
  ``mu = 1 / (1 + |(z - c) / a|^(2 b))``, width ``a``, slope ``b``, centre ``c``.

Powers are taken as ``exp(p log x)`` with ``x`` kept above the smallest normal float, so their
derivatives in every parameter stay finite where the base vanishes (the zeros of ``cos``, the
centre of a bell).
"""

import jax.numpy as jnp
import numpy as np

TINY = float(np.finfo(np.float64).tiny)


def power(x, p):
    """``x^p`` for ``x >= 0`` with finite derivatives at ``x = 0``."""
    return jnp.exp(p * jnp.log(jnp.maximum(x, TINY)))


def gaussian(z, a, b):
    return jnp.exp(-jnp.square(a * (z[:, None] - b)))


def elastic(z, a, b, c):
    d = a * (z[:, None] - b)
    return power(jnp.square(jnp.cos(d)) / (1.0 + jnp.square(d)), jnp.square(c))


def bell(z, a, b, c):
    return 1.0 / (1.0 + power(jnp.square((z[:, None] - c) / a), b))


# name -> (function, its parameters in order, the parameter that is the centre)
KINDS = {
    "gaussian": (gaussian, ("a", "b"), "b"),
    "elastic": (elastic, ("a", "b", "c"), "b"),
    "bell": (bell, ("a", "b", "c"), "c"),
}


def initial_parameters(kind, centres, spacing):
    """The partition of :func:`nnfbctl.fuzzy_systems.rules.RuleGrid` for ``kind``: sets centred on
    ``centres`` (shape ``(inputs, sets)``), neighbours ``spacing`` apart, overlapping at about
    a third to a half of their peak."""
    ones = np.ones_like(centres)
    if kind == "gaussian":
        return {"a": ones / spacing, "b": centres}
    if kind == "elastic":  # the first zero of cos^2 one and a half spacings out
        return {"a": ones * (np.pi / 3) / spacing, "b": centres, "c": ones}
    return {"a": ones * spacing / 2, "b": 2.0 * ones, "c": centres}


def widths(kind, params):
    """The width of every set of a grid's parameters (``{name: {signal: array}}``), flat:
    ``1 / |a|``, or a bell's ``a``."""
    a = jnp.concatenate([values.reshape(-1) for values in params["a"].values()])
    return a if kind == "bell" else 1.0 / jnp.abs(a)


def bounded_parameters(kind):
    """The parameters kept in a box by the tuning law: all but the centres."""
    _, names, centre = KINDS[kind]
    return tuple(name for name in names if name != centre)


def membership_signals(kind, params):
    """What the fuzzy controllers log of their sets: each parameter's norm over all signals
    (``membership_a_norm``, ...) and the smallest and largest width."""
    set_widths = widths(kind, params)
    norms = {f"membership_{name}_norm": jnp.sqrt(sum(jnp.sum(jnp.square(v))
                                                     for v in values.values()))
             for name, values in params.items()}
    return {**norms, "width_min": jnp.min(set_widths), "width_max": jnp.max(set_widths)}
