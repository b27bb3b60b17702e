"""A composition's defaults list and merged files computed once per process for each choice of
config groups, where Hydra computes them at every composition.

Hydra composes a config in steps: it builds the defaults list from the config groups chosen
(``plant=twolink``, ``+experiment=...``, ``hydra/launcher=batched``), loads and merges the files
it names, then applies the value overrides (``gains.Kv=30``) and fills ``hydra.runtime``. The
first two steps are about four fifths of a composition (0.06-0.1 s), and compositions that
differ in values only give them the same result: the members of a sweep composed as Hydra's
jobs, ``nnfb tune``'s trials, the test suite's checks. Both results are kept, keyed by what
they depend on, and handed out as copies:

* the defaults list by the config name, the group overrides in order (an override of a key that
  is a config group, told apart as Hydra's ``Overrides`` does; sweep overrides, which Hydra
  leaves out, left out) and the state of the search path. The value overrides of the list
  returned are the call's own.
* the merged config by the defaults list and the state of the search path.

The state of the search path: its sources in order; for each source that is a folder on disk
(``file://``, and a ``pkg://`` package installed as files), the size and modification time of
every file under it, so that a file edited, added or removed between compositions is a new state;
for the structured-config source, the nodes of Hydra's ConfigStore. A file modified in the last
two seconds makes the state *racy* (a second edit within the file system's clock tick can leave
size and time as they were): nothing is kept then, and the steps run as Hydra runs them. A step
that raises keeps nothing either, so an error is reported at every composition as before.
"""

import collections
import copy
import dataclasses
import importlib.resources
import os
import time

from hydra._internal import config_loader_impl
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra.core.config_store import ConfigStore

KEPT = 64  # results of each step kept (least recently used dropped first)
RACY_SECONDS = 2.0
HYDRAS_OWN = {}  # the functions replaced, as Hydra defines them
_defaults_lists = collections.OrderedDict()
_merged = collections.OrderedDict()


def install():
    """Wrap the defaults list's creation and the merge of its files (idempotent)."""
    if getattr(config_loader_impl.create_defaults_list, "nnfb_once", False):
        return
    create, merge = (config_loader_impl.create_defaults_list,
                     ConfigLoaderImpl._compose_config_from_defaults_list)
    HYDRAS_OWN.update(create=create, merge=merge)

    def create_defaults_list(repo, config_name, overrides_list, prepend_hydra, skip_missing):
        groups, values = split_overrides(repo, overrides_list)
        state = search_path_state(repo)
        key = (config_name, prepend_hydra, skip_missing, tuple(groups), state)
        kept = _get(_defaults_lists, key)
        if kept is None:
            kept = create(repo, config_name, overrides_list, prepend_hydra, skip_missing)
            if state is not None:
                _put(_defaults_lists, key, kept)
        return dataclasses.replace(kept, config_overrides=values,
                                   defaults=list(kept.defaults),
                                   overrides=copy.copy(kept.overrides))

    def compose_config_from_defaults_list(self, defaults, repo):
        state = search_path_state(repo)
        key = (tuple(dataclasses.astuple(d) for d in defaults), state)
        kept = _get(_merged, key)
        if kept is None:
            kept = merge(self, defaults, repo)
            if state is None:
                return kept
            _put(_merged, key, kept)
        return copy.deepcopy(kept)

    create_defaults_list.nnfb_once = True
    config_loader_impl.create_defaults_list = create_defaults_list
    ConfigLoaderImpl._compose_config_from_defaults_list = compose_config_from_defaults_list


def split_overrides(repo, overrides):
    """``(group override lines, value overrides)`` as Hydra's ``Overrides`` tells them apart:
    a value override sets a key that is not a config group, or sets a dict."""
    groups, values = [], []
    for override in overrides:
        if override.is_sweep_override():
            continue
        if isinstance(override.value(), dict) or not repo.group_exists(override.key_or_group):
            values.append(override)
        else:
            groups.append(override.input_line)
    return groups, values


def search_path_state(repo):
    """What the search path's configs are now (hashable), or ``None`` if a file in it was
    modified too recently to tell a later edit by its size and time."""
    newest, state = 0, []
    for source in repo.get_sources():
        files = ()
        if source.scheme() == "structured":
            files = _store_nodes(ConfigStore.instance().repo)
        elif (folder := _folder(source)) is not None:
            files = tuple(_files(folder))
            newest = max([newest, *(mtime for _, _, mtime in files)])
        state.append((source.scheme(), source.path, files))
    if time.time_ns() - newest < RACY_SECONDS * 1e9:
        return None
    return tuple(state)


def _folder(source):
    if source.scheme() == "file":
        return source.path
    if source.scheme() == "pkg":
        try:
            folder = importlib.resources.files(source.path.replace("/", "."))
        except (ImportError, TypeError, ValueError):  # no such package: Hydra reports it
            return None
        return str(folder) if os.path.isdir(str(folder)) else None
    return None


def _files(folder):
    for root, _dirs, names in os.walk(folder, followlinks=True):
        for name in names:
            try:
                stat = os.stat(os.path.join(root, name))
            except OSError:  # removed meanwhile
                continue
            yield os.path.join(root, name), stat.st_size, stat.st_mtime_ns


def _store_nodes(tree, prefix=""):
    nodes = []
    for name, node in sorted(tree.items()):
        if isinstance(node, dict):
            nodes.extend(_store_nodes(node, f"{prefix}{name}/"))
        else:
            nodes.append((f"{prefix}{name}", _Same(node)))
    return tuple(nodes)


class _Same:
    """A node of the store, equal only to itself (a node stored again is a new object; the
    reference keeps its identity from being reused while a key holds it)."""

    def __init__(self, node):
        self.node = node

    def __eq__(self, other):
        return isinstance(other, _Same) and other.node is self.node

    def __hash__(self):
        return id(self.node)


def _get(kept, key):
    if key in kept:
        kept.move_to_end(key)
        return kept[key]
    return None


def _put(kept, key, value):
    kept[key] = value
    if len(kept) > KEPT:
        kept.popitem(last=False)
