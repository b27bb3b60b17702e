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

The recording is streamed as Rerun encodes it, a block of :data:`SAMPLES_PER_CHUNK` samples of
one entity at a time, through a pipe that Python drains into the file: memory stays bounded by
one block however long the run (an in-memory stream would hold the whole encoded recording,
about twice the log, as Rerun repeats the time column per entity), and a failed write (a full
disk) raises an ``OSError`` here (Rerun's own file sink only logs it, and then waits forever to
finish its footer). The file is then read back and must hold every row sent before it is
renamed into place.
"""

import os
import shutil
import tempfile
import threading
import warnings
from collections import Counter
from contextlib import contextmanager
from pathlib import Path

import jax
import numpy as np

from nnfbctl.record.atomic import atomic_path
from nnfbctl.record.units import signal_units

TIMELINE = "time"
SAMPLES_PER_CHUNK = 16_384  # samples sent and written at a time


def _as_2d(values):
    return values[:, None] if values.ndim == 1 else values


def learning_signals(traj):
    """The controller's own signals and its diagnostics."""
    return [*traj.by_role("controller"), *traj.by_role("diagnostic")]


def write_recording(path, traj, plant, config_yaml, recording_id, files=None):
    """Write the recording to ``path`` (see :func:`~nnfbctl.record.atomic.atomic_path` for
    ``files``)."""
    import rerun as rr

    rows = Counter()
    with atomic_path(path, lambda tmp: check_recording(tmp, rows), files) as tmp:
        rec = rr.RecordingStream("nnfb", recording_id=recording_id)
        with _drained_into(tmp, rec):
            rows.update(_send(rec, rr, traj, plant, config_yaml))


@contextmanager
def _drained_into(path, rec):
    """Connect ``rec`` to a pipe whose bytes a thread copies into ``path`` as they come; on
    leaving, finish the recording (its footer) and raise the first error of the copy. The
    thread reads to the end even after a failed write, so that Rerun's writer never blocks."""
    folder = Path(tempfile.mkdtemp(prefix="nnfb-rrd-"))
    pipe = folder / "recording.rrd"
    errors = []
    try:
        os.mkfifo(pipe, 0o600)
        reader = os.open(pipe, os.O_RDONLY | os.O_NONBLOCK)
        keep_open = os.open(pipe, os.O_WRONLY | os.O_NONBLOCK)  # no end of file before Rerun's
        os.set_blocking(reader, True)

        def copy():
            out = os.open(path, os.O_WRONLY | os.O_TRUNC)  # created empty by atomic_path
            with os.fdopen(reader, "rb", buffering=0) as source:
                while chunk := source.read(1 << 20):
                    try:
                        while chunk and not errors:
                            chunk = chunk[os.write(out, chunk):]
                    except OSError as ex:
                        errors.append(ex)
            os.close(out)

        thread = threading.Thread(target=copy, daemon=True)
        thread.start()
        try:
            rec.save(str(pipe))
            yield
        finally:
            rec.flush()
            rec.disconnect()
            os.close(keep_open)
            thread.join()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    if errors:
        raise errors[0]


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
    units = signal_units(plant, traj.roles)

    def log_static(entity, archetype):
        rec.log(entity, archetype, static=True)
        rows[entity] += 1

    def send_columns(entity, columns_of):
        """``columns_of(samples)``: the entity's columns at the samples of a slice, sent and
        written a block of samples at a time (memory for one block, however long the run)."""
        for start in range(0, traj.n_samples, SAMPLES_PER_CHUNK):
            samples = slice(start, start + SAMPLES_PER_CHUNK)
            rec.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE, duration=traj.t[samples])],
                             columns=columns_of(samples))
            rec.flush()
        rows[entity] += traj.n_samples

    def send(entity, values, names, signal):
        """The series ``names`` of ``signal``, named with its unit."""
        values = _as_2d(np.asarray(values, float))
        log_static(entity, rr.SeriesLines(names=[f"{name} [{units[signal]}]" for name in names]))
        send_columns(entity, lambda samples: rr.Scalars.columns(scalars=values[samples]))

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
        send_columns(f"{entity}/state", lambda samples, points=points: rr.Points2D.columns(
            positions=points[samples]).partition(np.ones(len(points[samples]), int)))
        views.append(rrb.Spatial2DView(origin=entity,
                                       name=f"phase portrait: {vertical} against {horizontal}"))
    log_static("/config", rr.TextDocument(f"```yaml\n{config_yaml}```",
                                          media_type=rr.MediaType.MARKDOWN))
    views.append(rrb.TextDocumentView(origin="/config", name="config"))
    rec.send_blueprint(rrb.Blueprint(rrb.Grid(*views), collapse_panels=False))
    return rows


def drawing_series(plant, q, others):
    """The plant's drawing at every sample, ``(T, points, 2)``, in one compiled call (the
    mapped operations run one by one would each be compiled or looked up in the cache), kept
    with the engine's executables. Not fused, so that each operation rounds as on its own (no
    multiply-add contracted), and through XLA's current fusion emitters whatever ``XLA_FLAGS``
    says: the older ones, unfused, misplace the drawing's elements (XLA of JAX 0.10; the test
    suite uses them elsewhere, ``tests/conftest.py``)."""
    from nnfbctl.engine.simulate import call_kept, compiler_options

    def draw(plant, q, others):
        return jax.vmap(lambda q, kw: plant.drawing(q, **kw))(q, others)

    with compiler_options(xla_disable_hlo_passes="fusion", xla_cpu_use_fusion_emitters=True):
        return call_kept("drawing", draw, plant, q, others)


def _send_arm(rr, send_columns, traj, plant):
    q = traj[plant.position_output]
    others = {name: traj[name] for name in plant.drawing_outputs}
    size = min(SAMPLES_PER_CHUNK, 1 << max(len(q) - 1, 0).bit_length())  # few compiled shapes

    def drawing(samples):
        """The drawing at ``samples`` (a block of at most ``size``), computed on ``size``
        samples padded by repeating the last."""
        index = np.minimum(np.arange(samples.start, samples.start + size), len(q) - 1)
        count = min(len(q), samples.stop) - samples.start
        points = drawing_series(plant, q[index], {k: v[index] for k, v in others.items()})
        return np.asarray(points)[:count]

    # a block's (samples, points, 2) array as one batch of strips: a list of arrays would be
    # converted strip by strip (a 200,000-sample run: 7 s and 270 MB against 0.1 s)
    send_columns("/arm/links", lambda samples: rr.LineStrips2D.columns(strips=drawing(samples)))

    def joints(samples):
        points = drawing(samples)
        return rr.Points2D.columns(positions=points.reshape(-1, 2)).partition(
            np.full(len(points), points.shape[1]))

    send_columns("/arm/joints", joints)
