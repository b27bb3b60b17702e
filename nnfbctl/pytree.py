"""Components as JAX pytrees: numeric parameters are leaves, structure is static.

A component is a frozen dataclass. Fields created with :func:`static` (shapes, flags, names) go
into the tree definition, so changing them recompiles; every other field is a leaf, so a sweep over
it is one vmapped call and gradients flow through it.
"""

import dataclasses

import jax


def static(default=dataclasses.MISSING, **kwargs):
    """A structural field: part of the treedef, not a traced leaf."""
    metadata = {"static": True}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=metadata, **kwargs)
    return dataclasses.field(default=default, metadata=metadata, **kwargs)


def component(cls):
    """Make ``cls`` a frozen dataclass registered as a pytree."""
    cls = dataclasses.dataclass(frozen=True)(cls)
    fields = dataclasses.fields(cls)
    meta = [f.name for f in fields if f.metadata.get("static", False)]
    data = [f.name for f in fields if not f.metadata.get("static", False)]
    return jax.tree_util.register_dataclass(cls, data_fields=data, meta_fields=meta)


def replace(obj, **changes):
    return dataclasses.replace(obj, **changes)
