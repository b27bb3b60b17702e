"""Progress bars on a terminal, silence elsewhere."""

import sys


def progress_bar(description, enabled=True, unit="segment"):
    """A ``callback(done, total)`` drawing a tqdm bar on a terminal, or ``None``."""
    if not enabled or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = {}

    def update(done, total):
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, desc=description, leave=False, unit=unit)
        bar["bar"].n = round(done, 2)
        bar["bar"].refresh()
        if done >= total:
            bar["bar"].close()

    return update
