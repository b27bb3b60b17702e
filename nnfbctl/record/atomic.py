"""Files are written under a temporary name in their folder, checked, and only then renamed
into place: a file under its final name is complete. Several files of a run are renamed together
(:class:`FileSet`), so a run's folder holds all of its files or none of them."""

import errno
import os
import stat
from contextlib import contextmanager
from pathlib import Path

from nnfbctl.kernel.paths import display_path


class WriteError(OSError):
    """``WriteError(errno, reason, path)``: ``path`` could not be written completely."""

    def __str__(self):
        path = Path(self.filename)
        return f"cannot write {path.name} in {display_path(path.parent)}: {self.strerror}"


def _write_error(path, ex):
    if isinstance(ex, OSError) and ex.errno:
        return WriteError(ex.errno, os.strerror(ex.errno), str(path))
    detail = (str(ex).strip().splitlines() or [type(ex).__name__])[0]
    return WriteError(None, f"incomplete when read back ({detail})", str(path))


class FileSet:
    """Files staged by ``atomic_path(..., files=self)``, renamed into place together when the
    ``with`` block ends without error and removed if it does not. The files named in ``replaces``
    that the set does not write are removed when it is committed (stale files of an earlier
    run)."""

    def __init__(self, replaces=()):
        self.replaces = [Path(p) for p in replaces]
        self.staged = []  # (temporary, final) pairs

    def __enter__(self):
        return self

    def __exit__(self, kind, _value, _traceback):
        if kind is None:
            self.commit()
        else:
            self.discard()

    def commit(self):
        written = {path for _, path in self.staged}
        for stale in self.replaces:
            if stale not in written:
                stale.unlink(missing_ok=True)
        renamed = []
        try:
            for tmp, path in self.staged:
                os.replace(tmp, path)
                renamed.append(path)
        except OSError as ex:
            for path in renamed:
                path.unlink(missing_ok=True)
            self.discard()
            raise _write_error(path, ex) from ex
        self.staged = []

    def discard(self):
        for tmp, _ in self.staged:
            tmp.unlink(missing_ok=True)
        self.staged = []


def create_new(path):
    """Create ``path`` as a new, empty regular file of this process: whatever stood under that
    name before (a file left by a killed run, a planted symbolic link) is removed, not written
    through."""
    path.unlink(missing_ok=True)
    os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644))


def open_no_link(path, flags, mode=0o644):
    """``os.open`` that refuses a symbolic link or a file that is not a regular file (a FIFO
    would block) under ``path``: a :class:`WriteError` naming it."""
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK, mode)
    except OSError as ex:
        if ex.errno == errno.ELOOP:
            raise WriteError(ex.errno, "it is a symbolic link; nnfb writes no file through a "
                             "link", str(path)) from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise WriteError(errno.EINVAL, "it is not a regular file", str(path))
    os.set_blocking(fd, True)
    return fd


def write_file(path, text, verify=None):
    """``path`` written with ``text`` under a temporary name and renamed into place."""
    with atomic_path(path, verify) as tmp:
        (tmp.write_bytes if isinstance(text, bytes) else tmp.write_text)(text)


@contextmanager
def atomic_path(path, verify=None, files=None):
    """Yield a temporary path beside ``path`` to write. When the block ends, ``verify(tmp)``
    (if given) reads the file back and raises unless it is complete; then the file is renamed to
    ``path``, at once or, with ``files``, when that :class:`FileSet` is committed. On any
    failure the temporary file is removed and an I/O error of the block or the check is raised
    as :class:`WriteError` naming ``path``."""
    if files is None:
        with FileSet() as files, atomic_path(path, verify, files) as tmp:
            yield tmp
        return
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}{path.suffix}")  # a writer may go by it
    try:
        try:
            create_new(tmp)
            yield tmp
        except OSError as ex:
            raise _write_error(path, ex) from ex
        if verify is not None:
            try:
                verify(tmp)
            except Exception as ex:  # noqa: BLE001 - whatever fails, the file is not confirmed
                raise _write_error(path, ex) from ex
        files.staged.append((tmp, path))
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
