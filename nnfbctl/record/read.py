"""Reading the files of run and sweep folders, which people share and download: a file that is
truncated, empty, of the wrong shape or otherwise not what nnfb wrote is refused with one line
naming the file and what is wrong (:class:`UnreadableFile`), never a traceback. Listings (``nnfb
ls``, ``nnfb summary``) mark such a folder ``unreadable`` and go on."""

import json
from pathlib import Path

from nnfbctl.kernel.errors import ConfigError
from nnfbctl.kernel.paths import display_path

MAX_METADATA_BYTES = 64 * 2**20  # a metrics.json or overrides.yaml larger than this is not ours


class UnreadableFile(ConfigError):
    """``path`` exists but cannot be read as the file nnfb writes under its name."""

    def __init__(self, path, reason):
        self.path = Path(path)
        super().__init__(str(display_path(path)), f"unreadable: {reason}", absolute=True)


def _text(path):
    path = Path(path)
    try:
        if path.stat().st_size > MAX_METADATA_BYTES:
            raise UnreadableFile(path, f"larger than {MAX_METADATA_BYTES // 2**20} MB")
        return path.read_text()
    except UnicodeDecodeError:
        raise UnreadableFile(path, "not text") from None
    except OSError as ex:
        raise UnreadableFile(path, ex.strerror or type(ex).__name__) from None


def read_json_object(path, missing=None):
    """The JSON object in ``path`` as a dict (``missing`` if there is no file)."""
    if not Path(path).exists():
        return {} if missing is None else missing
    text = _text(path)
    try:
        value = json.loads(text)
    except json.JSONDecodeError as ex:
        reason = "empty" if not text.strip() else f"not JSON ({ex.msg} at line {ex.lineno})"
        raise UnreadableFile(path, reason) from None
    except ValueError as ex:  # an integer past Python's digit limit, ...
        raise UnreadableFile(path, str(ex).split(";")[0]) from None
    if not isinstance(value, dict):
        raise UnreadableFile(path, f"a JSON {type(value).__name__}, not an object")
    return value


def read_override_list(run):
    """The run's command-line overrides as written (``["gains.Kv=30", ...]``)."""
    return read_yaml_list(Path(run) / ".hydra" / "overrides.yaml")


def split_override(item):
    """``"+gains.Kv=30"`` -> ``("gains.Kv", "30")``."""
    key, _, value = item.partition("=")
    return key.lstrip("+~"), value


def read_yaml_list(path):
    """The YAML list in ``path`` (``[]`` if there is no file), each item as text."""
    import yaml

    if not Path(path).exists():
        return []
    text = _text(path)
    try:
        value = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as ex:
        mark = getattr(ex, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise UnreadableFile(path, f"malformed YAML{where}") from None
    if value is None:
        return []
    if not isinstance(value, list):
        raise UnreadableFile(path, f"a YAML {type(value).__name__}, not a list")
    return [str(item) for item in value]


def read_parquet(path, columns=None):
    """The table in the Parquet file ``path``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_table(path, columns=columns)
    except (pa.ArrowException, OSError) as ex:
        raise _not_parquet(path, ex) from None


def _not_parquet(path, ex):
    reason = str(ex).strip().splitlines()[0] if str(ex).strip() else type(ex).__name__
    return UnreadableFile(path, f"not a complete Parquet file ({reason})")


def read_parquet_metadata(path):
    """The key-value metadata of the Parquet file ``path``."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_schema(path).metadata or {}
    except (pa.ArrowException, OSError) as ex:
        raise _not_parquet(path, ex) from None


def json_field(path, raw, default):
    """The JSON text ``raw`` (bytes of a Parquet metadata field of ``path``) decoded, or
    ``default`` when ``raw`` is ``None``."""
    if raw is None:
        return default
    try:
        return json.loads(raw)
    except ValueError:
        raise UnreadableFile(path, "its metadata is not JSON") from None
