"""``recording.rrd``: the run as a Rerun recording, sent column-wise, with a default blueprint.

Entities, one per signal group, named by what the components declare:
``/joint_i/{actual,desired}`` (the plant's position output against the reference, q_i against
qd_i), ``/outputs/<name>`` (the plant's other outputs), ``/error/<name>`` (the tracking signals,
e and r), ``/input/<name>`` (tau), ``/learning/<signal>`` (the controller's signals and
diagnostics: weight norms, estimates, NN output), ``/arm`` (2-D drawing of the mechanism, for
plants that have one), ``/phase/<b>_vs_<a>`` (phase portraits of the plant's
:meth:`~nnfbctl.kernel.protocols.Plant.phase_planes`: the whole orbit, static, and the point at each
time) and ``/config`` (the resolved config, static). A plant without a tracked coordinate has
no ``/joint_i`` entities; its outputs go to ``/outputs``.

The recording is encoded in memory and written by Python, so that a failed write (a full disk)
raises an ``OSError`` here instead of being logged by Rerun's writer thread; the file is then read
back and must hold every row sent before it is renamed into place.
"""

import warnings
from collections import Counter
from functools import partial

import jax
import numpy as np

from nnfbctl.record.atomic import atomic_path
from nnfbctl.record.units import signal_units

TIMELINE = "time"


def _as_2d(values):
    return values[:, None] if values.ndim == 1 else values


def learning_signals(traj):
    """The controller's own signals and its diagnostics."""
    return [*traj.by_role("controller"), *traj.by_role("diagnostic")]


def write_recording(path, traj, plant, config_yaml, recording_id, files=None):
    """Write the recording to ``path`` (see :func:`~nnfbctl.record.atomic.atomic_path` for
    ``files``)."""
    import rerun as rr

    rec = rr.RecordingStream("nnfb", recording_id=recording_id)
    stream = rec.binary_stream()
    rows = _send(rec, rr, traj, plant, config_yaml)
    data = stream.read(flush=True)
    rec.disconnect()
    with atomic_path(path, lambda tmp: check_recording(tmp, rows), files) as tmp:
        tmp.write_bytes(data)


def check_recording(path, expected_rows=None):
    """Raise unless the recording at ``path`` ends with its footer, has a blueprint, and holds
    ``expected_rows[entity]`` rows (static and temporal) of each entity (if given)."""
    from rerun.chunk import RrdReader

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a file without footer warns here, and store() raises
        reader = RrdReader(str(path))
    reader.store()
    found = Counter()
    for chunk in reader.stream():
        found[chunk.entity_path] += chunk.num_rows
    short = [f"{entity}: {found[entity]} of {n} rows" for entity, n in
             (expected_rows or {}).items() if found[entity] != n]
    if short:
        raise ValueError(", ".join(short))
    if not reader.blueprints():
        raise ValueError("no blueprint")


def _send(rec, rr, traj, plant, config_yaml):
    """Log the run into ``rec``; return the number of rows sent per entity."""
    import rerun.blueprint as rrb

    rows = Counter()
    times = [rr.TimeColumn(TIMELINE, duration=traj.t)]
    units = signal_units(plant, traj.roles)

    def log_static(entity, archetype):
        rec.log(entity, archetype, static=True)
        rows[entity] += 1

    def send_columns(entity, columns):
        rec.send_columns(entity, indexes=times, columns=columns)
        rows[entity] += traj.n_samples

    def send(entity, values, names, signal):
        """The series ``names`` of ``signal``, named with its unit."""
        values = _as_2d(np.asarray(values, float))
        log_static(entity, rr.SeriesLines(names=[f"{name} [{units[signal]}]" for name in names]))
        send_columns(entity, rr.Scalars.columns(scalars=values))

    def send_named(entity, name):
        values = _as_2d(traj[name])
        k = values.shape[1]
        send(entity, values, [name] if k == 1 else [f"{name}_{i + 1}" for i in range(k)], name)

    position, desired = plant.position_output, traj.by_role("reference")
    views = []
    if position is not None and desired:
        (desired,) = desired
        n = traj[position].shape[1]
        for i in range(n):
            send(f"/joint_{i + 1}/actual", traj[position][:, i], [f"{position}_{i + 1}"],
                 position)
            send(f"/joint_{i + 1}/desired", traj[desired][:, i], [f"{desired}_{i + 1}"],
                 desired)
        views = [rrb.TimeSeriesView(origin=f"/joint_{i + 1}",
                                    name=f"joint {i + 1}: {position} vs {desired}")
                 for i in range(n)]
    groups = [("outputs", "other outputs", [o for o in traj.by_role("output") if o != position]),
              ("error", "tracking", traj.by_role("tracking")),
              ("input", "input", traj.by_role("input")),
              ("actuator", "actuator command and output", traj.by_role("actuator")),
              ("learning", "learning signals", learning_signals(traj))]
    for folder, title, names in groups:
        for name in names:
            send_named(f"/{folder}/{name}", name)
        if names:
            views.append(rrb.TimeSeriesView(origin=f"/{folder}",
                                            name=f"{title}: {', '.join(names)}"))
    if plant.can_draw():
        _send_arm(rr, send_columns, traj, plant)
        views.append(rrb.Spatial2DView(origin="/arm", name="arm"))
    columns = traj.columns() if plant.phase_planes() else {}
    for horizontal, vertical in plant.phase_planes():
        entity = f"/phase/{vertical}_vs_{horizontal}"
        points = np.stack([columns[horizontal], columns[vertical]], axis=1)
        log_static(f"{entity}/orbit", rr.LineStrips2D([points]))
        send_columns(f"{entity}/state", rr.Points2D.columns(positions=points).partition(
            [1] * len(points)))
        views.append(rrb.Spatial2DView(origin=entity,
                                       name=f"phase portrait: {vertical} against {horizontal}"))
    log_static("/config", rr.TextDocument(f"```yaml\n{config_yaml}```",
                                          media_type=rr.MediaType.MARKDOWN))
    views.append(rrb.TextDocumentView(origin="/config", name="config"))
    rec.send_blueprint(rrb.Blueprint(rrb.Grid(*views), collapse_panels=False))
    return rows


@partial(jax.jit, compiler_options={"xla_disable_hlo_passes": "fusion"})
def drawing_series(plant, q, others):
    """The plant's drawing at every sample, ``(T, points, 2)``, in one compiled call (the
    mapped operations run one by one would each be compiled or looked up in the cache). Not
    fused, so that each operation rounds as on its own (no multiply-add contracted)."""
    return jax.vmap(lambda q, kw: plant.drawing(q, **kw))(q, others)


def _send_arm(rr, send_columns, traj, plant):
    others = {name: traj[name] for name in plant.drawing_outputs}
    points = np.asarray(drawing_series(plant, traj[plant.position_output], others))
    # the (samples, points, 2) array as one batch of strips: a list of arrays would be
    # converted strip by strip (a 200,000-sample run: 7 s and 270 MB against 0.1 s)
    send_columns("/arm/links", rr.LineStrips2D.columns(strips=points))
    flat = points.reshape(-1, 2)
    send_columns("/arm/joints", rr.Points2D.columns(positions=flat).partition(
        [points.shape[1]] * points.shape[0]))
