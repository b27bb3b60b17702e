"""A sweep member's overrides: which only set values of existing keys (such a member is its base
config with those values put in, see :mod:`nnfbctl.commands.sweep.members`), the sweeper's check of
a batch on one member per base config, and ``overrides.yaml`` as Hydra writes it."""

import functools
import re

from hydra.core.override_parser.overrides_parser import OverridesParser

NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
SIMPLE_KEY = re.compile(r"^[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)+$")


def _number(text):
    return int(text) if re.fullmatch(r"[+-]?\d+", text) else float(text)


@functools.lru_cache(maxsize=1024)
def _parsed(text):
    """Hydra's parse of one override (the same text recurs in every member of a sweep)."""
    return OverridesParser.create().parse_overrides([text])[0]


def value_overrides(overrides):
    """``(group_overrides, {key: value})`` when every non-group override sets an existing key's
    value, else ``None`` (the member is composed by Hydra in full). Plain ``key.path=number``
    overrides, the bulk of a gain sweep, are read directly; the rest by Hydra's parser."""
    groups, values, rest = [], {}, []
    for text in overrides:
        key, sep, value = text.partition("=")
        if sep and SIMPLE_KEY.match(key) and not key.startswith("hydra.") and NUMBER.match(value):
            values[key] = _number(value)
        else:
            rest.append(text)
    for text in rest:
        item = _parsed(text)
        key = item.key_or_group
        if item.is_add() or item.is_delete() or item.is_force_add() or item.package:
            return None
        if "." in key and not key.startswith("hydra.") and SIMPLE_KEY.match(key):
            values[key] = item.value()
        elif "." not in key and "/" not in key:
            groups.append(text)
        else:
            return None
    return groups, values


def validate_representatives(validate):
    """Wrap a sweeper's ``validate_batch_is_legal`` to compose one member per distinct set of
    config-group choices instead of every member: a 1000-member gain sweep would otherwise be
    composed twice. Members refused for their values are recorded as failed by the launchers
    and the sweep goes on."""

    def validate_batch_is_legal(self, batch):
        representatives = {}
        for overrides in batch:
            split = value_overrides(overrides)
            representatives.setdefault(tuple(split[0]) if split else tuple(overrides), overrides)
        return validate(self, list(representatives.values()))

    return validate_batch_is_legal


def overrides_text(overrides):
    """``overrides.yaml`` as Hydra writes it: a YAML list of the override strings."""
    import yaml

    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return yaml.dump(list(overrides), Dumper=dumper, default_flow_style=False)
