"""JAX's persistent compilation cache, in the user's cache folder (``NNFB_CACHE_DIR`` to move it,
``NNFB_CACHE_DIR=off`` to disable), so a fresh process reuses the executables compiled before."""

import os
from pathlib import Path

import jax


def cache_dir():
    configured = os.environ.get("NNFB_CACHE_DIR")
    if configured:
        return None if configured.lower() in ("off", "0", "none") else Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "nnfb" / "jax"


def enable_persistent_cache():
    folder = cache_dir()
    if folder is None:
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return folder
