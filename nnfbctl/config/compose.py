"""Compose the project config outside a Hydra app (``nnfb tune``, tests, notebooks)."""

from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from nnfbctl.config import defaults_once, guard, parse_once
from nnfbctl.config.schema import register
from nnfbctl.kernel.paths import CONF_DIR


def compose(overrides=(), config_name="config"):
    register()
    guard.install()
    parse_once.install()
    defaults_once.install()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return hydra_compose(config_name=config_name, overrides=list(overrides))
