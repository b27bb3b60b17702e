"""A config is data: nothing but nnfb's own component factories (and Hydra's plugins in their
places) can be instantiated from it, from the command line, an experiment file, a sweep or
``nnfb tune``, and config-group options cannot reach files outside the config search path."""

import os
from pathlib import Path

import pytest
from conftest import nnfb

from nnfbctl.config import guard
from nnfbctl.kernel import registry
from nnfbctl.kernel.paths import CONF_DIR

PWNED = "pwned.txt"

# Attribute walks from nnfb's own modules to callables they imported, and plain outsiders.
WALKS = [
    ("reference", "nnfbctl.commands.cli.os.system"),
    ("reference", "nnfbctl.references.sinusoid.jnp.save"),
    ("plant", "nnfbctl.plants.twolink.MechanicalPlant.create"),
    ("plant", "nnfbctl.config.build.importlib.import_module"),
    ("controller", "nnfbctl.controllers.classical.pd.PD.create.__globals__"),
    ("controller", "nnfbctl.commands.runner.importlib.import_module"),
    ("controller", "nnfbctl.plants.twolink.TwoLinkArm.create"),  # a factory of another group
    ("controller", "os.system"),
    ("plant", "subprocess.call"),
]


def _shell_payload(group):
    return [f"+{group}.command=touch {PWNED}"]


def _one_error_line(result):
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("nnfb: error: "), result.stderr
    assert "Traceback" not in result.stderr + result.stdout
    return lines[0]


@pytest.mark.parametrize("group, target", WALKS)
def test_attribute_walks_are_refused_from_the_command_line(tmp_path, group, target):
    result = nnfb("run", f"{group}._target_={target}", *_shell_payload(group),
                  "sim.t_final=0.1", cwd=tmp_path)
    assert result.returncode == 2
    line = _one_error_line(result)
    assert f"{group}._target_: '{target}' is refused" in line
    assert not (tmp_path / PWNED).exists()
    assert not (tmp_path / "outputs").exists() or not any((tmp_path / "outputs").glob("*/*"))


@pytest.mark.parametrize("overrides, key", [
    (["hydra.launcher._target_=nnfbctl.commands.cli.os.system"], "hydra.launcher._target_"),
    (["hydra.sweeper._target_=nnfbctl.commands.app.shutil.rmtree"], "hydra.sweeper._target_"),
    (["+hydra.callbacks.evil._target_=os.system"], "hydra.callbacks.evil._target_"),
    (["+hydra.callbacks.evil._target_=nnfbctl.commands.sweep.summary.Callback.__init__"],
     "hydra.callbacks.evil._target_"),
    (["+hydra.sweeper.extra._target_=hydra._internal.core_plugins.basic_sweeper.BasicSweeper"],
     "hydra.sweeper.extra._target_"),
    (["+hydra.job_logging.handlers.evil.class=os.system",
      f"+hydra.job_logging.handlers.evil.command=touch {PWNED}"],
     "hydra.job_logging.handlers.evil.class"),
    (["+hydra.hydra_logging.handlers.evil.class=subprocess.Popen"],
     "hydra.hydra_logging.handlers.evil.class"),
    (["+hydra.job.env_set.LD_PRELOAD=evil.so"], "hydra.job.env_set"),
])
def test_hydra_node_cannot_run_code(tmp_path, overrides, key):
    result = nnfb("run", *overrides, "sim.t_final=0.1", cwd=tmp_path)
    assert result.returncode == 2
    assert _one_error_line(result).startswith(f"nnfb: error: {key}: ")
    assert not (tmp_path / PWNED).exists()


@pytest.mark.parametrize("body, key", [
    ("reference:\n  _target_: nnfbctl.commands.cli.os.system\n  command: touch pwned.txt\n",
     "reference._target_"),
    ("hydra:\n  job_logging:\n    formatters:\n      evil:\n        (): os.system\n"
     "        command: touch pwned.txt\n", "hydra.job_logging.formatters.evil.()"),
    ("hydra:\n  job_logging:\n    handlers:\n      console:\n        stream: ext://os.system\n",
     "hydra.job_logging.handlers.console.stream"),
])
def test_experiment_file_cannot_run_code(tmp_path, experiment_file, body, key):
    name = experiment_file("evil", "# @package _global_\n" + body)
    result = nnfb("run", f"experiment={name}", "sim.t_final=0.1", cwd=tmp_path)
    assert result.returncode == 2
    assert _one_error_line(result).startswith(f"nnfb: error: {key}: ")
    assert not (tmp_path / PWNED).exists()


def test_ray_runtime_env_hooks_are_refused(tmp_path, experiment_file):
    """From a file, Hydra's settings are refused as a whole; on the command line, ``ray.init``
    takes only its listed keys, so a runtime environment (whose hooks run code) is refused."""
    pytest.importorskip("hydra_plugins.hydra_ray_launcher", reason="the ray extra is not installed")
    hook = "hydra.launcher.ray.init.runtime_env.worker_process_setup_hook"
    name = experiment_file("ray", "# @package _global_\nhydra:\n  launcher:\n    ray:\n"
                           "      init:\n        runtime_env:\n"
                           "          worker_process_setup_hook: os.system\n")
    from_file = nnfb("run", "-m", "hydra/launcher=ray", f"experiment={name}", "sim.t_final=0.1",
                     cwd=tmp_path)
    assert from_file.returncode == 2
    assert _one_error_line(from_file).startswith(f"nnfb: error: {hook}: refused in ")
    from_command_line = nnfb("run", "-m", "hydra/launcher=ray", f"+{hook}=os.system",
                             "sim.t_final=0.1", cwd=tmp_path)
    assert from_command_line.returncode == 2
    assert _one_error_line(from_command_line).startswith(
        "nnfb: error: hydra.launcher.ray.init.runtime_env: refused; allowed: ")


def test_sweep_members_cannot_run_code(tmp_path):
    result = nnfb("run", "-m", "reference._target_=nnfbctl.commands.cli.os.system,os.system",
                  f"+reference.command=touch {PWNED}", "sim.t_final=0.1",
                  "hydra.sweep.dir=sweep", cwd=tmp_path)
    assert result.returncode != 0
    assert (result.stdout + result.stderr).count("is refused: not a reference factory") == 2
    assert not (tmp_path / PWNED).exists()


def test_tune_cannot_run_code(tmp_path):
    result = nnfb("tune", "reference._target_=nnfbctl.commands.cli.os.system",
                  f"+reference.command=touch {PWNED}", "sim.t_final=0.1", "--steps", "1",
                  cwd=tmp_path)
    assert result.returncode == 2
    line = _one_error_line(result)
    assert "reference._target_: 'nnfbctl.commands.cli.os.system' is refused" in line
    assert not (tmp_path / PWNED).exists()


def test_group_options_cannot_leave_the_config_folder(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "x.yaml").write_text("_target_: nnfbctl.plants.twolink.TwoLinkArm.create\n"
                                      "m1: 0.123\n")
    escape = os.path.relpath(elsewhere / "x", CONF_DIR / "plant")
    assert Path(CONF_DIR / "plant" / f"{escape}.yaml").resolve() == (elsewhere / "x.yaml")
    for option in (escape, str(elsewhere / "x")):
        result = nnfb("run", f"plant={option}", "sim.t_final=0.1", "hydra.run.dir=out",
                      cwd=tmp_path)
        assert result.returncode == 2
        line = _one_error_line(result)
        assert f"plant={option}: " in line
        # the relative path names an existing file: Hydra would load it, nnfb refuses it
        expected = "refused: an option is the name" if option == escape else "no such option"
        assert expected in line
        assert not (tmp_path / "out").exists()


def test_environment_values_reach_outputs_only_through_recorded_keys(tmp_path):
    env = {"NNFB_TEST_SECRET": "s3cr3t-value"}
    refused = nnfb("run", "+secret=${oc.env:NNFB_TEST_SECRET}", "sim.t_final=0.1",
                   "hydra.run.dir=out", cwd=tmp_path, env=env)
    assert refused.returncode == 2
    line = _one_error_line(refused)
    assert "secret: no such key; allowed: objective, controller, plant" in line
    assert not (tmp_path / "out").exists()
    assert "s3cr3t" not in refused.stderr + refused.stdout


def test_every_config_target_is_a_registered_factory_of_its_group():
    import yaml

    for group in registry.COMPONENT_PACKAGES:
        for path in sorted((CONF_DIR / group).glob("*.yaml")):
            target = yaml.safe_load(path.read_text())["_target_"]
            assert registry.resolve(target, group).target == target, path


def test_a_refused_controller_target_lists_every_controller_factory_in_the_subpackages(tmp_path):
    import yaml

    # a fresh process: the factories known are those registry.known found, none imported before
    result = nnfb("run", "controller._target_=nnfbctl.controllers.nope.Nope.create",
                  "sim.t_final=0.1", cwd=tmp_path)
    assert result.returncode == 2
    known = _one_error_line(result).partition("(known: ")[2].partition("; nnfb list")[0]
    configured = {".".join(yaml.safe_load(path.read_text())["_target_"].split(".")[-2:])
                  for path in (CONF_DIR / "controller").glob("*.yaml")}
    assert sorted(known.split(", ")) == sorted(configured)


@pytest.mark.parametrize("target", ["nnfbctl.controllers.classical.pd.PD",
                                    "nnfbctl.controllers.classical.pd",
                                    "nnfbctl.controllers.classical",
                                    "nnfbctl.controllers.classical.pd.PD.create.__func__",
                                    "nnfbctl.controllers.classical.pd.factory",
                                    "nnfbctl.controllers.robust.adaptive_robust.AdaptiveLIP.create",
                                    None, 3])
def test_registry_resolves_only_whole_registered_names(target):
    with pytest.raises(registry.UnknownTarget):
        registry.resolve(target, "controller")


def test_hydra_plugin_classes_are_looked_up_without_attribute_walks():
    assert guard.class_in_module("hydra._internal.core_plugins.basic_launcher.BasicLauncher",
                                 guard.PLUGIN_PACKAGES) is not None
    # BasicLauncher is reachable as an attribute of the launcher module, not held by this one
    assert guard.class_in_module("nnfbctl.commands.sweep.batched.Launcher.mro",
                                 guard.PLUGIN_PACKAGES) is None
    assert guard.class_in_module("os.PathLike", guard.PLUGIN_PACKAGES) is None
