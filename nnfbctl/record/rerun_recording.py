"""``recording.rrd``: the run as a Rerun recording, sent column-wise, with a default blueprint.

Entities, one per signal group:
``/joint_i/{actual,desired}`` (q_i against qd_i), ``/error/{e,r}``, ``/tau``,
``/learning/<signal>`` (weight norms, estimates, NN output), ``/arm`` (2-D drawing of the links,
for arms), and ``/config`` (the resolved config, static).

The recording is encoded in memory and written by Python, so that a failed write (a full disk)
raises an ``OSError`` here instead of being logged by Rerun's writer thread; the file is then read
back and must hold every row sent before it is renamed into place.
"""

import warnings
from collections import Counter

import numpy as np

from nnfbctl.record.atomic import atomic_path

TIMELINE = "time"
BASE_SIGNALS = ("q", "qdot", "qd", "e", "r", "tau")


def _as_2d(values):
    return values[:, None] if values.ndim == 1 else values


def learning_signals(traj):
    return [name for name in traj.signals if name not in BASE_SIGNALS]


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


def check_recording(path, expected_rows):
    """Raise unless the recording at ``path`` ends with its footer, has a blueprint, and holds
    ``expected_rows[entity]`` rows (static and temporal) of each entity."""
    from rerun.chunk import RrdReader

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a file without footer warns here, and store() raises
        reader = RrdReader(str(path))
    reader.store()
    found = Counter()
    for chunk in reader.stream():
        found[chunk.entity_path] += chunk.num_rows
    short = [f"{entity}: {found[entity]} of {n} rows" for entity, n in expected_rows.items()
             if found[entity] != n]
    if short:
        raise ValueError(", ".join(short))
    if not reader.blueprints():
        raise ValueError("no blueprint")


def _send(rec, rr, traj, plant, config_yaml):
    """Log the run into ``rec``; return the number of rows sent per entity."""
    import rerun.blueprint as rrb

    rows = Counter()
    times = [rr.TimeColumn(TIMELINE, duration=traj.t)]

    def log_static(entity, archetype):
        rec.log(entity, archetype, static=True)
        rows[entity] += 1

    def send_columns(entity, columns):
        rec.send_columns(entity, indexes=times, columns=columns)
        rows[entity] += traj.n_samples

    def send(entity, values, names):
        values = _as_2d(np.asarray(values, float))
        log_static(entity, rr.SeriesLines(names=names))
        send_columns(entity, rr.Scalars.columns(scalars=values))

    n = traj["q"].shape[1]
    for i in range(n):
        send(f"/joint_{i + 1}/actual", traj["q"][:, i], [f"q_{i + 1}"])
        send(f"/joint_{i + 1}/desired", traj["qd"][:, i], [f"qd_{i + 1}"])
    for name in ("e", "r"):
        send(f"/error/{name}", traj[name], [f"{name}_{i + 1}" for i in range(n)])
    send("/tau", traj["tau"], [f"tau_{i + 1}" for i in range(n)])
    learning = learning_signals(traj)
    for name in learning:
        values = _as_2d(traj[name])
        k = values.shape[1]
        send(f"/learning/{name}", values, [name] if k == 1 else
             [f"{name}_{i + 1}" for i in range(k)])

    views = [rrb.TimeSeriesView(origin=f"/joint_{i + 1}", name=f"joint {i + 1}: q vs qd")
             for i in range(n)]
    views += [rrb.TimeSeriesView(origin="/error", name="tracking errors e, r"),
              rrb.TimeSeriesView(origin="/tau", name="torques")]
    if learning:
        views.append(rrb.TimeSeriesView(origin="/learning", name="learning signals"))
    if hasattr(plant.model, "joint_positions"):
        _send_arm(rr, send_columns, traj, plant)
        views.append(rrb.Spatial2DView(origin="/arm", name="arm"))
    log_static("/config", rr.TextDocument(f"```yaml\n{config_yaml}```",
                                          media_type=rr.MediaType.MARKDOWN))
    views.append(rrb.TextDocumentView(origin="/config", name="config"))
    rec.send_blueprint(rrb.Blueprint(rrb.Grid(*views), collapse_panels=False))
    return rows


def _send_arm(rr, send_columns, traj, plant):
    import jax

    points = np.asarray(jax.vmap(plant.model.joint_positions)(traj["q"]))  # (T, links + 1, 2)
    send_columns("/arm/links", rr.LineStrips2D.columns(strips=list(points)))
    flat = points.reshape(-1, 2)
    send_columns("/arm/joints", rr.Points2D.columns(positions=flat).partition(
        [points.shape[1]] * points.shape[0]))
