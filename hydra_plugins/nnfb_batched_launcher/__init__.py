"""Hydra launcher ``hydra/launcher=batched`` (see :mod:`nnfbctl.commands.sweep.batched`)."""
