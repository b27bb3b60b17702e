"""Partitioned (structured) NN robot controller (002 eqs. 31-32, Fig. 7; CATALOG 3.4).

The robot function splits into four terms, each estimated by its own two-layer subnet tuned by
the rules of 002 Table 1 with the same filtered error ``r``::

    f(x) = M(q) zeta1 + Vm(q, qdot) zeta2 + G(q) + F(qdot)                    (eq. 31)
    M zeta1 = W_M^T sigma(V_M^T x_M),  Vm zeta2 = W_V^T sigma(V_V^T x_V),
    G = W_G^T sigma(V_G^T x_G),        F = W_F^T sigma(V_F^T x_F)             (eq. 32)

    tau = sum of the subnets + known terms + Kv r - v,  v = -Kz (||Z|| + Zm) r

with ``Z`` every subnet's weights. A term named in ``known`` is computed from the plant's model
instead (002: "if some terms ... are well known, e.g. inertia matrix M(q) and gravity G(q),
their NNs can be replaced by equations that compute them"); as for ``ct``, the controller takes
the plant's own nominal model (no payload), never the plant at run time.

The seed does not give the subnets' inputs; they are the arguments of each term, with the joint
angles as ``q`` (``input=plain``) or as ``[cos q_r, sin q_r, q_p]`` (``input=preprocessed``,
002 eq. 33): ``x_M = [1, zeta1, q]``, ``x_V = [1, zeta2, q, qdot]``, ``x_G = [1, q]``,
``x_F = [1, qdot, sgn(qdot)]``. Each subnet has ``hidden_<term>`` sigmoid units, ``W(0) = 0`` and
``V(0)`` uniform on ``[-V_init_scale, V_init_scale]`` (one seeded generator, subnets in the order
M, Vm, G, F).

Logged: ``W_<term>_norm``, ``V_<term>_norm`` per subnet, ``nn_output`` (the subnets' sum);
diagnostic ``lyapunov_r = r^T M r / 2``.
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.controllers.base import FilteredErrorController, filtered_errors
from nnfbctl.controllers.nn.lewis_nn import NetGains, check_robust_gains
from nnfbctl.kernel.errors import (
    ConfigError,
    require_integer,
    require_nonnegative,
    require_positive,
    require_seed,
    show,
)
from nnfbctl.kernel.linalg import mv, tmv
from nnfbctl.kernel.protocols import require
from nnfbctl.kernel.pytree import component, static
from nnfbctl.kernel.registry import factory
from nnfbctl.networks.inputs import NNInput
from nnfbctl.networks.sigmoid import sigmoid_layer, with_bias
from nnfbctl.networks.tuning import backprop_rates, robustifying_term, tracking_lyapunov

TERMS = ("M", "Vm", "G", "F")


def subnet_inputs(nn_input, meas, err):
    """``{term: x_term}`` (with the bias unit)."""
    q = nn_input.joint_features(meas.q)
    return {"M": with_bias(jnp.concatenate([err.zeta1, q])),
            "Vm": with_bias(jnp.concatenate([err.zeta2, q, meas.qdot])),
            "G": with_bias(q),
            "F": with_bias(jnp.concatenate([meas.qdot, jnp.sign(meas.qdot)]))}


def subnet_input_sizes(nn_input, n):
    q = nn_input.joint_feature_count(n)
    return {"M": 1 + n + q, "Vm": 1 + 2 * n + q, "G": 1 + q, "F": 1 + 2 * n}


def known_term(model, term, meas, err):
    """The term of eq. 31 computed from the model."""
    if term == "M":
        return mv(model.M(meas.q), err.zeta1)
    if term == "Vm":
        return mv(model.Vm(meas.q, meas.qdot), err.zeta2)
    if term == "G":
        return model.G(meas.q)
    return model.F(meas.qdot)


def known_terms_list(known):
    if known is None:
        return ()
    names = [known] if isinstance(known, str) else known
    if not isinstance(names, list | tuple) or any(n not in TERMS for n in names):
        raise ConfigError("known", f"must be a list of terms from {', '.join(TERMS)}, "
                          f"got {show(known)}")
    if len(set(names)) != len(names):
        raise ConfigError("known", f"names a term twice: {show(known)}")
    return tuple(t for t in TERMS if t in names)


@component
class PartitionedNN(FilteredErrorController):
    Kv: jnp.ndarray
    Lam: jnp.ndarray
    net: NetGains  # one set of constants for every subnet
    V0: dict  # {term: V(0)} of the subnets that are estimated
    model: object  # the plant's model, for the known terms (an empty tuple when there are none)
    known: tuple = static(())
    nn_input: NNInput = static(NNInput())

    @factory("controller")
    @classmethod
    def create(cls, Kv, Lam, plant, known=None, hidden_M: int = 10, hidden_Vm: int = 10,
               hidden_G: int = 5, hidden_F: int = 5, F: float = 50.0, G: float = 10.0,
               kappa: float = 0.1, Kz: float = 0.1, Zm: float = 20.0,
               V_init_scale: float = 1.0, seed: int = 0, input: str = "plain"):
        for key, value in (("F", F), ("G", G), ("kappa", kappa)):
            require_positive(key, value)
        check_robust_gains(Kz, Zm)
        require_nonnegative("V_init_scale", V_init_scale)
        require_seed("seed", seed)
        known = known_terms_list(known)
        hidden = {"M": hidden_M, "Vm": hidden_Vm, "G": hidden_G, "F": hidden_F}
        for term, units in hidden.items():
            require_integer(f"hidden_{term}", units, 1)
        if len(known) == len(TERMS):
            raise ConfigError("known", "names every term: nothing is left for a net "
                              "(that is computed torque; use controller=ct)")
        model = ()  # an empty pytree: a sweep stacks the components' leaves
        if known:
            require(plant, "rigid_body_model", "known", "a known term (computed from the model)")
            model = plant.model
        nn_input = NNInput.create(input, plant)
        sizes = subnet_input_sizes(nn_input, Kv.shape[0])
        rng = np.random.default_rng(seed)
        V0 = {term: jnp.asarray(rng.uniform(-V_init_scale, V_init_scale,
                                            size=(sizes[term], hidden[term])))
              for term in TERMS if term not in known}
        return cls(Kv, Lam, NetGains.create(F, G, kappa, Kz, Zm), V0, model, known, nn_input)

    def initial_state(self):
        n = self.Kv.shape[0]
        return {term: {"W": jnp.zeros((V.shape[1] + 1, n)), "V": V}
                for term, V in self.V0.items()}

    def control(self, t, meas, ref, z):
        err = filtered_errors(meas, ref, self.Lam)
        r = err.r
        inputs = subnet_inputs(self.nn_input, meas, err)
        f_hat = jnp.zeros_like(r)
        rates, signals, norms = {}, {}, []
        for term, net in z.items():
            x = inputs[term]
            layer = sigmoid_layer(net["V"], x)
            f_hat = f_hat + tmv(net["W"], layer[0])
            W_dot, V_dot = backprop_rates(net["W"], net["V"], x, layer, r, self.net.F,
                                          self.net.G, self.net.kappa)
            rates[term] = {"W": W_dot, "V": V_dot}
            W_norm, V_norm = jnp.linalg.norm(net["W"]), jnp.linalg.norm(net["V"])
            signals[f"W_{term}_norm"], signals[f"V_{term}_norm"] = W_norm, V_norm
            norms += [W_norm, V_norm]
        known = sum((known_term(self.model, term, meas, err) for term in self.known),
                    jnp.zeros_like(r))
        v = robustifying_term(self.net.Kz, self.net.Zm, norms, r)
        tau = f_hat + known + mv(self.Kv, r) - v
        return tau, rates, {**signals, "nn_output": f_hat}

    def diagnostics(self, plant, t, meas, ref, z):
        return tracking_lyapunov(plant, t, meas, filtered_errors(meas, ref, self.Lam).r)
