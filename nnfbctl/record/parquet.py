"""``timeseries.parquet``: one row per logged sample, the resolved config, package versions, status
and each signal's role (``nnfb.roles``: output, reference, tracking, input, controller,
diagnostic) in the schema metadata."""

import json

import pyarrow as pa
import pyarrow.parquet as pq

from nnfbctl.record.atomic import atomic_path


def write_timeseries(path, traj, config_yaml, versions):
    table = pa.table(traj.columns())
    metadata = {
        b"nnfb.config": config_yaml.encode(),
        b"nnfb.versions": json.dumps(versions).encode(),
        b"nnfb.status": traj.status.encode(),
        b"nnfb.roles": json.dumps(traj.roles).encode(),
    }
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), **metadata})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
