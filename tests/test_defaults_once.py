"""Defaults lists and merged files kept per choice of config groups
(nnfbctl.config.defaults_once): compositions identical to Hydra's own, value overrides the
call's own, an edited, added or recently written file seen, an error raised every time."""

import os
import time

import pytest
from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from hydra._internal import config_loader_impl
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from nnfbctl.config import defaults_once
from nnfbctl.config.compose import compose
from nnfbctl.kernel.paths import CONF_DIR, EXPERIMENTS_DIR

CASES = [[], ["plant=flexjoint", "controller=nn_observer", "gains.Kv=31"],
         ["experiment=nn_friction", "sim.t_final=3"],
         ["plant=linear_discrete", "controller=none", "sim=map", "hydra/launcher=joblib"],
         ["+gains.extra=1", "hydra.job.chdir=true", "plant.m1=2.5"]]


def composed(overrides):
    """The whole composition, ``hydra`` node included."""
    compose()  # installs nnfb's wrappers
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = hydra_compose(config_name="config", overrides=list(overrides),
                            return_hydra_config=True)
    return OmegaConf.to_yaml(cfg)


def hydras_own(monkeypatch, overrides):
    with monkeypatch.context() as patched:
        patched.setattr(config_loader_impl, "create_defaults_list",
                        defaults_once.HYDRAS_OWN["create"])
        patched.setattr(ConfigLoaderImpl, "_compose_config_from_defaults_list",
                        defaults_once.HYDRAS_OWN["merge"])
        return composed(overrides)


def kept_keys():
    """What is kept (by key: a result kept while the store is full drops another, so the
    number kept would not tell)."""
    return frozenset(defaults_once._defaults_lists), frozenset(defaults_once._merged)


def aged(path, seconds=60):
    os.utime(path, (time.time() - seconds,) * 2)
    return path


@pytest.fixture
def old_experiment(experiment_file):
    """An experiment file written a while ago (outside the racy window)."""
    def write(name, text, age=60):
        name = experiment_file(name, text)
        aged(EXPERIMENTS_DIR / f"{name}.yaml", age)
        return name
    return write


@pytest.mark.parametrize("overrides", CASES)
def test_a_kept_composition_is_the_one_hydra_makes(monkeypatch, overrides):
    first = composed(overrides)
    before = kept_keys()
    again = composed(overrides)
    assert kept_keys() == before  # the second came from what the first kept
    assert first == again == hydras_own(monkeypatch, overrides)


def test_value_overrides_are_the_calls_own_and_a_kept_config_is_not_changed():
    first = compose(["plant=twolink", "gains.Kv=3"])
    first.plant.m1 = 99.0
    before = kept_keys()
    second = compose(["plant=twolink", "gains.Kv=4"])
    assert kept_keys() == before
    assert (first.gains.Kv, second.gains.Kv) == (3, 4)
    assert second.plant.m1 == compose(["plant=twolink"]).plant.m1 != 99.0


def test_an_edited_file_of_the_same_size_is_read_again(old_experiment):
    name = old_experiment("once_edit", "# @package _global_\ngains:\n  Kv: 31.0\n")
    assert compose([f"experiment={name}"]).gains.Kv == 31.0
    path = EXPERIMENTS_DIR / f"{name}.yaml"
    path.write_text("# @package _global_\ngains:\n  Kv: 32.0\n")
    aged(path, 30)  # a different time, the same size
    assert compose([f"experiment={name}"]).gains.Kv == 32.0


def test_a_file_written_just_now_keeps_nothing_and_is_read(experiment_file):
    name = experiment_file("once_racy", "# @package _global_\ngains:\n  Kv: 41.0\n")
    before = kept_keys()
    assert compose([f"experiment={name}"]).gains.Kv == 41.0
    assert kept_keys() == before
    (EXPERIMENTS_DIR / f"{name}.yaml").write_text("# @package _global_\ngains:\n  Kv: 42.0\n")
    assert compose([f"experiment={name}"]).gains.Kv == 42.0  # same size, maybe the same time


def test_an_option_added_to_a_group_is_found(old_experiment):
    name = f"_test_once_added_{os.getpid()}"
    with pytest.raises(Exception, match=name):
        compose([f"experiment={name}"])
    assert old_experiment("once_added", "# @package _global_\ngains:\n  Kv: 7.0\n") == name
    assert compose([f"experiment={name}"]).gains.Kv == 7.0


def test_an_error_is_raised_at_every_composition():
    for _ in range(2):
        with pytest.raises(Exception, match="no_such_plant"):
            compose(["plant=no_such_plant"])
