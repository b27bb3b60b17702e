"""``recording.rrd``: the run as a Rerun recording, sent column-wise, with a default blueprint.

Entities, one per signal group, named by what the components declare:
``/joint_i/{actual,desired}`` (the plant's position output against the reference, q_i against
qd_i), ``/outputs/<name>`` (the plant's other outputs), ``/error/<name>`` (the tracking signals,
e and r), ``/input/<name>`` (tau), ``/learning/<signal>`` (the controller's signals and
diagnostics: weight norms, estimates, NN output), ``/arm`` (2-D drawing of the mechanism, for
plants that have one), and ``/config`` (the resolved config, static).
"""

import numpy as np

from nnfbctl.record.atomic import atomic_path

TIMELINE = "time"
def _as_2d(values):
    return values[:, None] if values.ndim == 1 else values


def learning_signals(traj):
    """The controller's own signals and its diagnostics."""
    return [*traj.by_role("controller"), *traj.by_role("diagnostic")]


def write_recording(path, traj, plant, config_yaml, recording_id):
    import rerun as rr
    import rerun.blueprint as rrb

    rec = rr.RecordingStream("nnfb", recording_id=recording_id)
    with atomic_path(path) as tmp:
        rec.save(str(tmp))
        times = [rr.TimeColumn(TIMELINE, duration=traj.t)]

        def send(entity, values, names):
            values = _as_2d(np.asarray(values, float))
            rec.log(entity, rr.SeriesLines(names=names), static=True)
            rec.send_columns(entity, indexes=times, columns=rr.Scalars.columns(scalars=values))

        def send_named(entity, name):
            values = _as_2d(traj[name])
            k = values.shape[1]
            send(entity, values, [name] if k == 1 else [f"{name}_{i + 1}" for i in range(k)])

        position, (desired,) = plant.position_output, traj.by_role("reference")
        n = traj[position].shape[1]
        for i in range(n):
            send(f"/joint_{i + 1}/actual", traj[position][:, i], [f"{position}_{i + 1}"])
            send(f"/joint_{i + 1}/desired", traj[desired][:, i], [f"{desired}_{i + 1}"])
        views = [rrb.TimeSeriesView(origin=f"/joint_{i + 1}",
                                    name=f"joint {i + 1}: {position} vs {desired}")
                 for i in range(n)]
        groups = [("outputs", "other outputs", [o for o in traj.by_role("output")
                                                if o != position]),
                  ("error", "tracking", traj.by_role("tracking")),
                  ("input", "input", traj.by_role("input")),
                  ("learning", "learning signals", learning_signals(traj))]
        for folder, title, names in groups:
            for name in names:
                send_named(f"/{folder}/{name}", name)
            if names:
                views.append(rrb.TimeSeriesView(origin=f"/{folder}",
                                                name=f"{title}: {', '.join(names)}"))
        if plant.drawing(traj[position][0]) is not None:
            _send_arm(rec, rr, times, traj, plant)
            views.append(rrb.Spatial2DView(origin="/arm", name="arm"))
        rec.log("/config", rr.TextDocument(f"```yaml\n{config_yaml}```",
                                           media_type=rr.MediaType.MARKDOWN), static=True)
        views.append(rrb.TextDocumentView(origin="/config", name="config"))
        rec.send_blueprint(rrb.Blueprint(rrb.Grid(*views), collapse_panels=False))
        rec.flush()
        rec.disconnect()


def _send_arm(rec, rr, times, traj, plant):
    import jax

    points = np.asarray(jax.vmap(plant.drawing)(traj[plant.position_output]))  # (T, links + 1, 2)
    rec.send_columns("/arm/links", indexes=times,
                     columns=rr.LineStrips2D.columns(strips=list(points)))
    flat = points.reshape(-1, 2)
    rec.send_columns("/arm/joints", indexes=times,
                     columns=rr.Points2D.columns(positions=flat).partition(
                         [points.shape[1]] * points.shape[0]))
