"""Where the project's config and experiments live (the package is installed from a clone)."""

from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent
CONF_DIR = PROJECT_ROOT / "conf"
EXPERIMENTS_DIR = PROJECT_ROOT / "experiments"
RUN_ROOTS = ("outputs", "multirun")


def display_path(path):
    """``path`` relative to the working folder when it lies under it, else as it is."""
    path = Path(path)
    try:
        return path.resolve().relative_to(Path.cwd().resolve())
    except ValueError:
        return path
