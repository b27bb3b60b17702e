"""Errors that reach the user as one line naming the key and what is allowed."""

import numpy as np


class ConfigError(ValueError):
    """A configuration value is refused; ``key`` is its dotted path where known."""

    def __init__(self, key, message):
        self.key = key
        super().__init__(f"{key}: {message}" if key else message)

    def under(self, prefix):
        """The same error with the key placed under a config group, e.g. ``plant.m1``."""
        key = f"{prefix}.{self.key}" if self.key else prefix
        return ConfigError(key, str(self).split(": ", 1)[-1] if self.key else str(self))


def require_positive(key, value):
    arr = np.asarray(value, dtype=float)
    if not np.all(arr > 0):
        raise ConfigError(key, f"must be > 0, got {_show(value)}")


def require_nonnegative(key, value):
    arr = np.asarray(value, dtype=float)
    if not np.all(arr >= 0):
        raise ConfigError(key, f"must be >= 0, got {_show(value)}")


def gain_matrix(key, value, n):
    """A gain as an ``n x n`` symmetric positive definite matrix: a scalar means ``value I``,
    a list of ``n`` a diagonal matrix, a list of ``n`` lists the matrix itself."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = arr * np.eye(n)
    elif arr.shape == (n,):
        arr = np.diag(arr)
    elif arr.shape != (n, n):
        raise ConfigError(key, f"must be a scalar, a list of {n} or a {n}x{n} matrix, got {value}")
    if not np.allclose(arr, arr.T) or np.linalg.eigvalsh(arr).min() <= 0:
        raise ConfigError(key, f"must be symmetric positive definite, got {_show(value)}")
    return arr


def _show(value):
    return np.asarray(value).tolist() if not np.isscalar(value) else value
