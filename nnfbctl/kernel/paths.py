"""Where the project's config and experiments live (the package is installed from a clone)."""

from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[2]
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


def timestamped_folder(*parts):
    """``outputs/[PARTS/]DATE/TIME``, named as Hydra names a run folder (``hydra.run.dir``)."""
    from datetime import datetime

    return Path(RUN_ROOTS[0], *parts, datetime.now().strftime("%Y-%m-%d/%H-%M-%S-%f"))
