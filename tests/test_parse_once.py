"""Config files parsed once per process (nnfbctl.config.parse_once): compositions identical to
Hydra's own, an edited file read again, a malformed one named with its line."""

import pytest
import yaml
from hydra._internal.config_repository import CachingConfigRepository
from omegaconf import OmegaConf

from nnfbctl.config import parse_once
from nnfbctl.config.compose import compose
from nnfbctl.kernel.paths import EXPERIMENTS_DIR

CASES = [[], ["plant=flexjoint", "controller=nn_observer"], ["experiment=nn_friction"],
         ["plant=linear_discrete", "controller=none", "sim=map", "hydra/launcher=joblib"]]


def hydras_own_composition(monkeypatch, overrides):
    with monkeypatch.context() as patched:
        patched.setattr(OmegaConf, "load", staticmethod(parse_once.HYDRAS_OWN["load"]))
        patched.setattr(CachingConfigRepository, "__init__", parse_once.HYDRAS_OWN["init"])
        return compose(overrides)


@pytest.mark.parametrize("overrides", CASES)
def test_a_composition_is_the_one_hydra_makes(monkeypatch, overrides):
    compose(overrides)  # every file parsed and kept
    ours = compose(overrides)
    theirs = hydras_own_composition(monkeypatch, overrides)
    assert OmegaConf.load is not parse_once.HYDRAS_OWN["load"]
    assert OmegaConf.to_yaml(ours) == OmegaConf.to_yaml(theirs)


def test_an_edited_file_is_read_again(experiment_file):
    name = experiment_file("parse_once", "# @package _global_\ngains:\n  Kv: 31.0\n")
    assert compose([f"experiment={name}"]).gains.Kv == 31.0
    (EXPERIMENTS_DIR / f"{name}.yaml").write_text("# @package _global_\ngains:\n  Kv: 32.0\n")
    assert compose([f"experiment={name}"]).gains.Kv == 32.0


def test_a_kept_text_is_not_changed_by_a_config_made_from_it(experiment_file):
    name = experiment_file("parse_kept", "# @package _global_\nplant:\n  q0: [0.1, 0.2]\n")
    first = compose([f"experiment={name}"])
    first.plant.q0[0] = 9.0
    assert list(compose([f"experiment={name}"]).plant.q0) == [0.1, 0.2]


def test_a_malformed_file_names_its_line_and_is_not_kept(experiment_file):
    text = "# @package _global_\nplant:\n  m1: [1\n"
    name = experiment_file("parse_malformed", text)
    for _ in range(2):
        with pytest.raises(Exception) as failed:
            compose([f"experiment={name}"])
        mark = next(e for e in (failed.value, failed.value.__cause__, failed.value.__context__)
                    if isinstance(e, yaml.MarkedYAMLError)).problem_mark
        assert mark.name.endswith(f"{name}.yaml") and mark.line == 3
    assert text not in parse_once.PARSED
