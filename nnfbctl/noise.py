"""Seeded signals held constant over a period, so that a noisy or random input is a deterministic
function of time: every integrator stage at the same time sees the same value, and a run is
reproducible from its seed."""

import functools

import jax
import jax.numpy as jnp


@functools.lru_cache(maxsize=1024)
def key_from_seed(seed: int) -> jax.Array:
    return jax.random.key_data(jax.random.key(int(seed)))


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
