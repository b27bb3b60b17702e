"""Each config file parsed once per process, where Hydra parses it at every composition.

A composition loads about two dozen files (the project's groups and Hydra's own), and a sweep,
``nnfb tune`` or the test suite composes hundreds of times: about a quarter of each composition
was PyYAML parsing the same texts again and deep-copying Hydra's ConfigStore. Two changes that
keep every result identical:

* ``OmegaConf.load`` of an open file parses a text it has not seen and keeps the plain Python
  data keyed by the text itself; a text seen before becomes a new config from a copy of that
  data (a file edited between compositions is a new text; a malformed one raises as before,
  with the file's name and line, and is not kept).
* Hydra copies its config repository for every composition so that a search path added by one
  composition does not leak into the next; the copy of the structured-config source copied the
  whole ConfigStore with it. The copy now shares the store, which is never written through a
  source (``ConfigStore.load`` hands out copies). Hydra's plugin scan executes the module of
  that source again (a new class), so the copy is changed where it is made, in
  ``CachingConfigRepository``.
"""

import copy
import io

import yaml
from hydra._internal.config_repository import CachingConfigRepository
from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf
from omegaconf._utils import get_yaml_loader

PARSED: dict[str, object] = {}
MAX_PARSED = 2048  # texts kept; the project and Hydra hold about a hundred
HYDRAS_OWN = {}  # the functions replaced, as Hydra and OmegaConf define them


def install():
    """Wrap ``OmegaConf.load`` and share the store in copies of the source (idempotent)."""
    if getattr(OmegaConf.load, "nnfb_parses_once", False):
        return
    load = OmegaConf.load
    HYDRAS_OWN.update(load=load, init=CachingConfigRepository.__init__)

    def load_parsed_once(file_):
        if not hasattr(file_, "read"):
            return load(file_)
        text = file_.read()
        if text not in PARSED:
            stream = io.StringIO(text)
            stream.name = getattr(file_, "name", "<file>")  # the name PyYAML's errors give
            obj = yaml.load(stream, Loader=get_yaml_loader())
            if obj is not None and not isinstance(obj, (list, dict, str)):
                raise OSError(f"Invalid loaded object type: {type(obj).__name__}")
            if len(PARSED) >= MAX_PARSED:
                PARSED.clear()
            PARSED[text] = obj
        obj = copy.deepcopy(PARSED[text])
        return OmegaConf.create() if obj is None else OmegaConf.create(obj)

    load_parsed_once.nnfb_parses_once = True
    OmegaConf.load = staticmethod(load_parsed_once)
    CachingConfigRepository.__init__ = copy_sharing_the_store


def copy_sharing_the_store(caching_repository, delegate):
    """``CachingConfigRepository.__init__``: the delegate deep-copied but for the ConfigStore
    (a deep copy takes what its memo already holds as it is)."""
    store = ConfigStore.instance()
    caching_repository.delegate = copy.deepcopy(delegate, {id(store): store})
    caching_repository.cache = {}
