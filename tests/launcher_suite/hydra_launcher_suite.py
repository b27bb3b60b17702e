"""Hydra's own launcher test suites against ``hydra/launcher=batched``, parametrized as Hydra's
launcher plugins parametrize them in their tests. Another app's task runs as with Hydra's basic
launcher. Run in a process of its own by ``tests/test_sweeps.py`` (the suites compose Hydra's
test apps, which the config guard of nnfb's own tests would refuse as foreign primary
configs): ``pytest tests/launcher_suite/hydra_launcher_suite.py --confcutdir
tests/launcher_suite``."""

from hydra.test_utils.launcher_common_tests import IntegrationTestSuite, LauncherTestSuite
from pytest import mark


@mark.parametrize("launcher_name, overrides", [("batched", [])])
class TestBatchedLauncher(LauncherTestSuite):
    pass


@mark.parametrize("task_launcher_cfg, extra_flags",
                  [({}, ["-m", "hydra/launcher=batched"])])
class TestBatchedLauncherIntegration(IntegrationTestSuite):
    pass
