"""Seeded signals held constant over a period, so that a noisy or random input is a deterministic
function of time: every integrator stage at the same time sees the same value, and a run is
reproducible from its seed."""

import functools

import jax
import jax.numpy as jnp
import numpy as np


@functools.lru_cache(maxsize=1024)
def key_from_seed(seed: int) -> jax.Array:
    """The data of ``jax.random.key(seed)``. For JAX's default generator (threefry) that is
    the seed's high and low 32 bits, written here without the two eager operations (each a
    compilation, or a cache lookup, in a fresh process) that ``jax.random.key`` runs."""
    seed = int(seed)
    if jax.config.jax_default_prng_impl == "threefry2x32" and 0 <= seed < 2**63:
        return jax.device_put(np.array([seed >> 32, seed & 0xFFFFFFFF], np.uint32))
    return jax.random.key_data(jax.random.key(seed))


def held_normal(key_data, t, period, shape):
    """Standard normal sample of the sequence indexed by ``floor(t / period)``."""
    index = jnp.floor(t / period).astype(jnp.int32)
    key = jax.random.fold_in(jax.random.wrap_key_data(key_data), index)
    return jax.random.normal(key, shape)


def held_uniform(key_data, t, period, shape):
    """Uniform sample on [-1, 1] of the sequence indexed by ``floor(t / period)``."""
    index = jnp.floor(t / period).astype(jnp.int32)
    key = jax.random.fold_in(jax.random.wrap_key_data(key_data), index)
    return jax.random.uniform(key, shape, minval=-1.0, maxval=1.0)
