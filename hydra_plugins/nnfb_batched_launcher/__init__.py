"""Hydra launcher ``hydra/launcher=batched`` (see :mod:`nnfbctl.sweep.batched`)."""
