"""Adaptive fuzzy logic controller with tuned membership functions (001 "Fuzzy logic
controllers"; 000 and 001 "Elastic fuzzy logic control"; CATALOG 3.4 ``fuzzy``,
``fuzzy_elastic``).

    tau = W^T Phi(z) + Kv r

``Phi`` the normalized basis of the rule grid ``rules`` (:mod:`nnfbctl.fuzzy_systems.rules`)
over the signals it names, estimating the arm's function ``f = M zeta1 + Vm zeta2 + G + F``
(002 eq. 21) as the NN controllers do; the seed writes ``u = -Kv r - g_hat`` with the opposite
sign convention for ``u``. ``W`` and the membership parameters are tuned by the laws of
:mod:`nnfbctl.fuzzy_systems.tuning`:

* ``fuzzy``: Gaussian sets ``exp(-a^2 (z - b)^2)``, ``a`` and ``b`` tuned (gains ``Ka, ka``,
  ``Kb, kb``);
* ``fuzzy_elastic``: elastic sets ``[cos^2(a (z - b)) / (1 + a^2 (z - b)^2)]^(c^2)`` with the
  elasticity ``c`` tuned too (``Kc, kc``), ``W' = Kw (Phi - A a - B b - C c) r^T - ...``.

``W(0) = 0``; the sets start evenly spread over each signal's range. Logged: ``W_norm``, the
norms of the membership parameters (``membership_a_norm``, ...), the smallest and largest set
width (``width_min``, ``width_max``: ``1 / |a|``) and the fuzzy system's output
``fuzzy_output``.
"""

import jax.numpy as jnp

from nnfbctl.controllers.base import FilteredErrorController
from nnfbctl.fuzzy_systems.membership import KINDS, bounded_parameters, membership_signals
from nnfbctl.fuzzy_systems.rules import DEFAULT_RULES, RuleGrid, rule_inputs
from nnfbctl.fuzzy_systems.tuning import project, tuned_rates, tuning_gains
from nnfbctl.kernel.linalg import mv, tmv
from nnfbctl.kernel.pytree import component
from nnfbctl.kernel.registry import factory


@component
class AdaptiveFuzzy(FilteredErrorController):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    grid: RuleGrid
    initial_params: dict
    Kw: float
    kw: float
    rates: dict
    leakages: dict
    bound_ratio: float

    @classmethod
    def build(cls, kind, Kv, Lam, rules, Kw, kw, gains, bound_ratio):
        checked = tuning_gains(Kw, kw, gains, KINDS[kind][1], bound_ratio)
        grid, params = RuleGrid.create("rules", rules, Kv.shape[0], kind)
        return cls(Kv, Lam, grid, params, *checked)

    @factory("controller")
    @classmethod
    def gaussian(cls, Kv, Lam, rules=None, Kw: float = 5000.0, kw: float = 1e-4,
                 Ka: float = 1.0, ka: float = 0.1, Kb: float = 1.0, kb: float = 0.1,
                 bound_ratio: float = 10.0):
        """``fuzzy``: Gaussian sets, centres and widths tuned."""
        return cls.build("gaussian", Kv, Lam, rules or DEFAULT_RULES, Kw, kw,
                         {"Ka": Ka, "ka": ka, "Kb": Kb, "kb": kb}, bound_ratio)

    @factory("controller")
    @classmethod
    def elastic(cls, Kv, Lam, rules=None, Kw: float = 5000.0, kw: float = 1e-4,
                Ka: float = 1.0, ka: float = 0.1, Kb: float = 1.0, kb: float = 0.1,
                Kc: float = 0.1, kc: float = 0.1, bound_ratio: float = 10.0):
        """``fuzzy_elastic``: elastic sets, centres, widths and elasticities tuned."""
        return cls.build("elastic", Kv, Lam, rules or DEFAULT_RULES, Kw, kw,
                         {"Ka": Ka, "ka": ka, "Kb": Kb, "kb": kb, "Kc": Kc, "kc": kc},
                         bound_ratio)

    def initial_state(self):
        n = self.Kv.shape[0]
        return {"W": jnp.zeros((self.grid.n_rules, n)), "membership": self.initial_params}

    def control(self, t, meas, ref, z):
        W, params = z["W"], z["membership"]
        inputs = rule_inputs(meas, ref, self.Lam)
        r = inputs["r"]
        Phi, W_dot, params_dot = tuned_rates(
            lambda p: self.grid.basis(inputs, p), params, self.initial_params, W, r,
            self.Kw, self.kw, self.rates, self.leakages)
        f_hat = tmv(W, Phi)
        tau = f_hat + mv(self.Kv, r)
        signals = {"W_norm": jnp.linalg.norm(W), **membership_signals(self.grid.kind, params),
                   "fuzzy_output": f_hat}
        return tau, {"W": W_dot, "membership": params_dot}, signals

    def after_step(self, z):
        return {**z, "membership": project(z["membership"], self.initial_params,
                                           bounded_parameters(self.grid.kind),
                                           self.bound_ratio)}
