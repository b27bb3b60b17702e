"""The small records that pass between components (NamedTuples, hence pytrees)."""

from typing import NamedTuple

import jax


class Measurement(NamedTuple):
    """What the controller sees of a mechanical plant (possibly noisy)."""

    q: jax.Array
    qdot: jax.Array


class DesignDocument(NamedTuple):
    """A design folder's ``design.json`` (read and checked when the run is built), handed to a
    controller that runs a design (``Controller.design_folder_key``)."""

    folder: str
    document: dict


class ReferenceSample(NamedTuple):
    """Desired trajectory and its first two derivatives at one time."""

    qd: jax.Array
    qd_dot: jax.Array
    qd_ddot: jax.Array
