"""``recording.rrd``: the run as a Rerun recording, sent column-wise, with a default blueprint.

Entities, one per signal group:
``/joint_i/{actual,desired}`` (q_i against qd_i), ``/error/{e,r}``, ``/tau``,
``/learning/<signal>`` (weight norms, estimates, NN output), ``/arm`` (2-D drawing of the links,
for arms), and ``/config`` (the resolved config, static).
"""

import numpy as np

from nnfbctl.record.atomic import atomic_path

TIMELINE = "time"
BASE_SIGNALS = ("q", "qdot", "qd", "e", "r", "tau")


def _as_2d(values):
    return values[:, None] if values.ndim == 1 else values


def learning_signals(traj):
    return [name for name in traj.signals if name not in BASE_SIGNALS]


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
        if plant.drawing(traj["q"][0]) is not None:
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

    points = np.asarray(jax.vmap(plant.drawing)(traj["q"]))  # (T, links + 1, 2)
    rec.send_columns("/arm/links", indexes=times,
                     columns=rr.LineStrips2D.columns(strips=list(points)))
    flat = points.reshape(-1, 2)
    rec.send_columns("/arm/joints", indexes=times,
                     columns=rr.Points2D.columns(positions=flat).partition(
                         [points.shape[1]] * points.shape[0]))
