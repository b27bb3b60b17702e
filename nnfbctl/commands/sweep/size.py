"""The size of a sweep, counted before Hydra's basic sweeper expands it.

``BasicSweeper.sweep`` turns ``gains.Kv=range(1,10000001)`` into ten million override lists
before any launcher sees them (gigabytes, minutes, no output). A basic sweeper's ``sweep`` is
wrapped as it is made (:func:`limit_sweep_size`, installed when the app is imported) to count
the members from the parsed overrides first and refuse a sweep larger than
``hydra.launcher.max_members`` with the numbers.
"""

import decimal
import functools
import math

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import ChoiceSweep, RangeSweep

from nnfbctl.kernel.errors import ConfigError

DEFAULT_MAX_MEMBERS = 10_000  # with a launcher that has no max_members of its own


def range_length(sweep, key):
    start, stop, step = sweep.start, sweep.stop, sweep.step
    if step == 0:
        raise ConfigError(key, f"range({start}, {stop}, 0): the step must not be 0")
    if all(isinstance(v, int) for v in (start, stop, step)):
        return len(range(start, stop, step))
    start, stop, step = (decimal.Decimal(v) for v in (start, stop, step))  # as Hydra counts
    return max(0, math.ceil((stop - start) / step))


def values_per_key(overrides):
    """``{key: number of values}`` of parsed overrides, a repeated key counted once (the last
    wins, as in the basic sweeper)."""
    counts = {}
    for override in overrides:
        key = override.get_key_element()
        value = override.value()
        if not override.is_discrete_sweep():
            counts[key] = 1
        elif isinstance(value, RangeSweep):
            counts[key] = range_length(value, key)
        elif isinstance(value, ChoiceSweep):
            counts[key] = len(value.list)
        else:  # a glob over a group's options
            counts[key] = sum(1 for _ in override.sweep_iterator())
    return counts


def check_sweep_size(overrides, launcher):
    """The number of members of the sweep of ``overrides``; refused above the ``launcher``'s
    ``max_members`` (or :data:`DEFAULT_MAX_MEMBERS` for a launcher without that option)."""
    counts = values_per_key(overrides)
    members = math.prod(counts.values())
    limit = getattr(launcher, "max_members", None)
    if members <= (limit or DEFAULT_MAX_MEMBERS):
        return members
    swept = sorted((n, key) for key, n in counts.items() if n > 1)
    product = " x ".join(f"{n} ({key})" for n, key in reversed(swept))
    product = f"{product} = {members}" if len(swept) > 1 else str(members)
    raise ConfigError(swept[-1][1], f"the sweep would have {product} members; "
                      f"the limit is {limit_text(limit)}")


def limit_text(limit):
    """The limit on members a launcher sets (``None``: it has none of its own)."""
    return (f"hydra.launcher.max_members = {limit} (raise it to run this sweep)" if limit
            else f"{DEFAULT_MAX_MEMBERS} with this launcher (hydra/launcher=batched takes "
            "hydra.launcher.max_members)")


def check_trial_count(n_trials, launcher):
    """Refuse an optimizing sweeper's ``n_trials`` above the ``launcher``'s ``max_members``
    (each trial is a member of the sweep folder)."""
    limit = getattr(launcher, "max_members", None)
    if not isinstance(n_trials, int) or isinstance(n_trials, bool) or n_trials < 1:
        raise ConfigError("hydra.sweeper.n_trials", f"must be an integer >= 1, got {n_trials!r}")
    if n_trials > (limit or DEFAULT_MAX_MEMBERS):
        raise ConfigError("hydra.sweeper.n_trials", f"{n_trials} trials would be {n_trials} "
                          f"members; the limit is {limit_text(limit)}")


def limit_optuna_trials(sweeper):
    """Check the Optuna sweeper's ``n_trials`` against its launcher once the launcher is set up
    (before the first trial)."""
    impl = sweeper.sweeper
    sweep = impl.sweep

    def sweep_within_limit(arguments):
        check_trial_count(impl.n_trials, impl.launcher)
        return sweep(arguments)

    impl.sweep = sweep_within_limit


def limit_sweep_size(instantiate_sweeper):
    """Wrap ``Plugins.instantiate_sweeper`` so that a basic sweeper refuses a sweep above its
    launcher's ``max_members`` before expanding it, and the Optuna sweeper a number of trials
    above it. (Hydra re-executes the module of ``BasicSweeper`` when it scans for plugins, so
    the class itself cannot be patched.)"""

    @functools.wraps(instantiate_sweeper)
    def instantiate_limited_sweeper(self, **kwargs):
        from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

        sweeper = instantiate_sweeper(self, **kwargs)
        if type(sweeper).__name__ == "OptunaSweeper" and hasattr(sweeper, "sweeper"):
            limit_optuna_trials(sweeper)
        if isinstance(sweeper, BasicSweeper):
            sweep = sweeper.sweep

            def sweep_within_limit(arguments):
                parser = OverridesParser.create(config_loader=sweeper.hydra_context.config_loader)
                overrides = parser.parse_overrides([*sweeper._parse_config(), *arguments])
                check_sweep_size(overrides, sweeper.launcher)
                return sweep(arguments)

            sweeper.sweep = sweep_within_limit
        return sweeper

    return instantiate_limited_sweeper
