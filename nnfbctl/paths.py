"""Where the project's config and experiments live (the package is installed from a clone)."""

from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent
CONF_DIR = PROJECT_ROOT / "conf"
EXPERIMENTS_DIR = PROJECT_ROOT / "experiments"
RUN_ROOTS = ("outputs", "multirun")
