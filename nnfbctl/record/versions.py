"""Versions of what produced a run, stored with its outputs."""

import platform
from importlib import metadata

PACKAGES = ("nnfb", "jax", "jaxlib", "numpy", "hydra-core", "omegaconf", "rerun-sdk", "pyarrow")


def versions():
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out
