"""The unit of every logged column, from what the plant declares (``Plant.units``): its outputs
and input as declared, the reference and the tracking error ``e`` in the unit of the tracked
output, the filtered error ``r = edot + Lam e`` in that unit per second, the actuator's command
and output in the input's unit, time in s (for a discrete-time plant ``t`` counts its steps:
unit ``step``, each ``Plant.sample_time`` seconds where it is a sampled system). A controller's
own signals and the diagnostics (weight norms, estimates, Lyapunov functions) are in arbitrary
units."""

from nnfbctl.kernel.protocols import ARBITRARY

TIME_UNIT = "s"
STEP_UNIT = "step"


def per_second(unit):
    return f"{unit}/s"


def signal_units(plant, roles):
    """``{signal: unit}`` for the signals ``roles`` names (``{signal: role}`` of a run)."""
    declared = plant.units
    tracked = declared.get(plant.position_output, ARBITRARY) if plant.position_output else None
    by_role = {"reference": tracked, "controller": ARBITRARY, "diagnostic": ARBITRARY}
    tracking = {"e": tracked, "r": per_second(tracked) if tracked else None}
    units = {}
    for name, role in roles.items():
        if role == "tracking":
            unit = tracking.get(name, ARBITRARY)
        elif role in by_role:
            unit = by_role[role]
        else:
            unit = declared.get(name, ARBITRARY)
        units[name] = unit or ARBITRARY
    return units


def column_units(plant, traj):
    """``{column: unit}`` for the columns of ``traj.columns()`` (a vector signal's ``name_i``
    columns share its unit)."""
    units = signal_units(plant, traj.roles)
    columns = {"t": STEP_UNIT if plant.discrete_time else TIME_UNIT}
    for name, value in traj.signals.items():
        names = [name] if value.ndim == 1 else [f"{name}_{i + 1}" for i in range(value.shape[1])]
        columns.update(dict.fromkeys(names, units[name]))
    return columns
