"""``world``: what the world adds to any plant (one config node, ``conf/world/``).

* a bounded disturbance on the plant's input, ``tau_d(t)``: none, ``amplitude sin(frequency t)``
  or seeded uniform noise in ``[-amplitude, amplitude]`` held over ``disturbance_period``
  (000, 002: the ``tau_d`` of the arm's equation);
* a payload change: at ``payload_time`` the plant's payload parameter (the last link's mass of an
  arm) grows by ``payload_mass`` (004, "sudden load change");
* the sensors: which of the plant's outputs the controller sees (``measured``, default all), and
  seeded Gaussian noise of standard deviation ``noise[output]`` on each, held over
  ``noise_period``.

:func:`World.create` checks the values; :meth:`World.bind` fits them to a built plant (its
number of inputs, its outputs, whether it has a payload) and raises errors under ``world.``.
"""

import jax.numpy as jnp
import numpy as np

from nnfbctl.kernel.errors import ConfigError, require_nonnegative, require_positive, require_seed
from nnfbctl.kernel.noise import held_normal, held_uniform, key_from_seed
from nnfbctl.kernel.pytree import component, leaf, replace, static
from nnfbctl.kernel.registry import factory

DISTURBANCES = ("none", "sine", "noise")


@component
class Disturbance:
    """``tau_d(t)``, one entry per plant input."""

    amplitude: jnp.ndarray
    frequency: jnp.ndarray
    key: jnp.ndarray
    period: float
    kind: str = static("none")

    def __call__(self, t):
        if self.kind == "none":
            return jnp.zeros_like(self.amplitude)
        if self.kind == "sine":
            return self.amplitude * jnp.sin(self.frequency * t)
        return self.amplitude * held_uniform(self.key, t, self.period, self.amplitude.shape)

    def bound(self):
        """``b_d`` with ``||tau_d(t)|| <= b_d`` at every ``t`` (002 eq. 30): each entry is at most
        its amplitude, so ``b_d`` is the norm of the amplitudes; 0 without a disturbance."""
        return 0.0 if self.kind == "none" else float(np.linalg.norm(self.amplitude))


@component
class World:
    disturbance: Disturbance
    payload_mass: jnp.ndarray
    payload_time: jnp.ndarray
    noise_std: dict  # output name -> standard deviation, for the measured outputs with noise
    noise_key: jnp.ndarray
    noise_period: jnp.ndarray
    measured: tuple | None = static(None)
    has_payload: bool = static(False)

    @factory("world")
    @classmethod
    def create(cls, disturbance: str = "none", disturbance_amplitude=0.0,
               disturbance_frequency=1.0, disturbance_period: float = 0.01,
               payload_mass: float = 0.0, payload_time: float = 0.0, noise=None,
               noise_period: float = 1e-3, measured=None, seed: int = 0):
        if disturbance not in DISTURBANCES:
            raise ConfigError("disturbance",
                              f"must be one of {list(DISTURBANCES)}, got {disturbance!r}")
        require_nonnegative("disturbance_amplitude", disturbance_amplitude)
        require_positive("disturbance_period", disturbance_period)
        require_nonnegative("payload_time", payload_time)
        require_positive("noise_period", noise_period)
        require_seed("seed", seed)
        noise = dict(noise or {})
        for name, std in noise.items():
            require_nonnegative(f"noise.{name}", std)
        if measured is not None:
            measured = tuple(measured)
            if not measured or not all(isinstance(m, str) for m in measured):
                raise ConfigError("measured", f"must be a list of output names, got {measured}")
        dist = Disturbance(leaf(disturbance_amplitude), leaf(disturbance_frequency),
                           key_from_seed(seed + 1), leaf(disturbance_period), kind=disturbance)
        return cls(dist, leaf(payload_mass), leaf(payload_time),
                   {k: float(v) for k, v in noise.items() if float(v) > 0},
                   key_from_seed(seed), leaf(noise_period), measured,
                   has_payload=float(payload_mass) != 0.0)

    @classmethod
    def ideal(cls, n_inputs=1):
        return cls.create().bind_shape(n_inputs)

    def bind_shape(self, n_inputs):
        def per_input(key, value):
            arr = np.asarray(value, float)
            if arr.ndim == 0 or arr.shape == (n_inputs,):
                return leaf(arr, shape=(n_inputs,))
            raise ConfigError(f"world.{key}", f"must be a scalar or a list of {n_inputs} (one "
                              f"per plant input), got {arr.tolist()}")

        d = self.disturbance
        return replace(self, disturbance=replace(
            d, amplitude=per_input("disturbance_amplitude", d.amplitude),
            frequency=per_input("disturbance_frequency", d.frequency)))

    def bind(self, plant):
        """This world fitted to ``plant``: errors name the ``world.`` key."""
        outputs = plant.outputs
        for name in self.noise_std:
            if name not in outputs:
                raise ConfigError(f"world.noise.{name}", f"the plant has no output {name!r}; "
                                  f"its outputs: {', '.join(outputs)}")
        for name in self.measured or ():
            if name not in outputs:
                raise ConfigError("world.measured", f"the plant has no output {name!r}; its "
                                  f"outputs: {', '.join(outputs)}")
        if self.has_payload and plant.payload_parameter is None:
            raise ConfigError("world.payload_mass", "this plant has no payload")
        return self.bind_shape(plant.n_inputs)

    def measured_outputs(self, outputs):
        return outputs if self.measured is None else tuple(
            name for name in outputs if name in self.measured)

    def sensor_noise(self, t, sizes):
        """Noise per output name for outputs of ``sizes`` (``{name: size}``, in the plant's
        order): one held normal draw over all of them, scaled per output; ``None`` without
        noise."""
        if not self.noise_std:
            return None
        w = held_normal(self.noise_key, t, self.noise_period, (sum(sizes.values()),))
        noise, start = {}, 0
        for name, size in sizes.items():
            noise[name] = self.noise_std.get(name, 0.0) * w[start:start + size]
            start += size
        return noise

    def payload_at(self, t):
        return jnp.where(t >= self.payload_time, self.payload_mass, 0.0)


def in_world(plant, **world):
    """``plant`` in the world of :meth:`World.create`'s keyword arguments (for library use:
    ``in_world(TwoLinkArm.create(), noise={"q": 1e-3})``)."""
    return plant.with_world(World.create(**world).bind(plant))
