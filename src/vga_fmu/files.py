"""The ground floor of file handling: bounded reads of files a user names, whole-or-nothing writes.

Reading (:func:`open_input`, :func:`read_bytes`, :func:`read_text`): a path that
comes from a user (a scenario's table file, a CSV to compare, a ``summary.json``,
a sweep file) is opened only when it is a regular file (after following
symbolic links) no larger than a stated bound. A device (``/dev/zero``), a FIFO
that nobody writes, a socket or a folder is refused with one message naming the
file, before anything is read; the read itself stops one byte past the bound,
so a file that grows while it is read is refused as well. The error,
:class:`InputFileError`, is both an :class:`OSError` and a :class:`ValueError`
(as :class:`io.UnsupportedOperation` is), so callers that report either give
its message.

Writing (:func:`atomic_output`, :func:`write_bytes_atomic`): the data goes to a
temporary file beside the target, which is then renamed over it, so a reader
sees the old file or the new one, never half of one. The target must be a
regular file or not exist: a device node, a FIFO or a folder at the path is
refused (a rename would replace ``/dev/null`` itself). A full disk, a quota or
a read-only file system ends in one :class:`OutputFileError` naming the path;
the temporary file is removed on every exit path. On it, the result files:
JSON (:func:`write_json_atomic`), CSV tables (:func:`write_rows_csv`,
:func:`write_structured_csv`, read back by :func:`read_csv`) and PNG figures
(:func:`save_figure_atomic`).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import json
import os
import stat
import sys
import tempfile
from pathlib import Path

#: bound of a CSV table a scenario or a comparison reads (a 4.5e6-row table is 173 MB)
MAX_TABLE_BYTES = 256 << 20
#: bound of a JSON file a command reads (summary.json, markers)
MAX_JSON_BYTES = 64 << 20
#: bound of a small text file (options, sweep files, YAML)
MAX_TEXT_BYTES = 16 << 20


class _PathError(OSError, ValueError):
    def __init__(self, path, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path, self.reason = str(path), reason


class InputFileError(_PathError):
    """A file named by a user that is not read: not a regular file, or larger than its bound.
    ``str()`` is ``"<path>: <reason>"``; ``.path`` and ``.reason`` hold the two."""


class OutputFileError(_PathError):
    """An output path that cannot be written: not a regular file, or the write failed (full disk)."""


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _size(n: int) -> str:
    for unit, shift in (("GiB", 30), ("MiB", 20), ("KiB", 10)):
        if n >= 1 << shift:
            return f"{n / (1 << shift):.4g} {unit}"
    return f"{n} bytes"


def _refuse_kind(path, mode: int, what: str) -> InputFileError:
    return InputFileError(path, f"{_kind(mode)}, not a regular file: the {what} must be a regular file "
                                f"(devices, FIFOs and folders are not read)")


def _refuse_size(path, size: int, limit: int, what: str) -> InputFileError:
    return InputFileError(path, f"{_size(size)}, larger than the {_size(limit)} a {what} may be")


def open_input(path, limit: int, what: str = "file"):
    """``path`` opened for binary reading, if it is a regular file of at most ``limit`` bytes.

    ``what`` names the file's role in the messages ("table file", "summary.json"). Raises
    :class:`InputFileError` for anything else, :class:`OSError` (FileNotFoundError ...) when it
    cannot be opened. A FIFO is opened without blocking (and then refused).
    """
    st = os.stat(path)  # follows symbolic links: a link to /dev/zero is a device
    if not stat.S_ISREG(st.st_mode):
        raise _refuse_kind(path, st.st_mode, what)
    if st.st_size > limit:
        raise _refuse_size(path, st.st_size, limit, what)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    try:
        st = os.fstat(fd)  # what was opened (it may have been swapped since the stat)
        if not stat.S_ISREG(st.st_mode):
            raise _refuse_kind(path, st.st_mode, what)
        if st.st_size > limit:
            raise _refuse_size(path, st.st_size, limit, what)
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_bytes(path, limit: int, what: str = "file") -> bytes:
    """The bytes of the regular file ``path`` of at most ``limit`` bytes (see :func:`open_input`)."""
    with open_input(path, limit, what) as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:  # it grew while it was read
        raise _refuse_size(path, len(data), limit, what)
    return data


def read_text(path, limit: int, what: str = "file", encoding: str = "utf-8") -> str:
    """The text of the regular file ``path`` (see :func:`read_bytes`); UnicodeDecodeError if not text."""
    return read_bytes(path, limit, what).decode(encoding)


def check_output_file(path) -> Path:
    """Refuse an output path at which something other than a regular file exists (following links)."""
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return path
    except OSError as e:
        if e.errno in (errno.ENOTDIR, errno.ELOOP, errno.ENAMETOOLONG):
            raise OutputFileError(path, f"cannot be written: {e.strerror}") from None
        return path  # e.g. a dangling link's target folder cannot be read: the write says why
    if not stat.S_ISREG(st.st_mode):
        raise OutputFileError(path, f"{_kind(st.st_mode)}, not a regular file: an output is written as a new "
                                    f"regular file and never replaces {_kind(st.st_mode)}; name a file")
    return path


def _write_failed(path, e: OSError) -> OutputFileError:
    if e.errno in (errno.ENOSPC, errno.EDQUOT):
        why = "no space left on the device (disk full or quota reached)"
    else:
        why = e.strerror or str(e)
    return OutputFileError(path, f"cannot write: {why}; nothing written (an existing file is kept)")


@contextlib.contextmanager
def atomic_output(path, mode: int | None = None):
    """A temporary path beside ``path`` to write; renamed over ``path`` when the block ends normally.

    The target is checked first (:func:`check_output_file`); the parent folders are created; the
    file gets ``mode`` (default: the umask's, as ``open()`` would give it). Any :class:`OSError`
    while writing or renaming (a full disk) becomes one :class:`OutputFileError` naming ``path``.
    The temporary file never outlives the block.
    """
    path = check_output_file(path)
    tmp = None
    try:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            os.close(fd)
        except OSError as e:
            raise _write_failed(path, e) from None
        try:
            yield Path(tmp)
            os.chmod(tmp, file_mode() if mode is None else mode)  # mkstemp made it 0600
            check_output_file(path)  # nothing else appeared at the path while it was written
            os.replace(tmp, path)
            tmp = None
        except OutputFileError:
            raise
        except OSError as e:
            raise _write_failed(path, e) from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.remove(tmp)


def write_bytes_atomic(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` whole or not at all (see :func:`atomic_output`), umask's file mode."""
    path = Path(path)
    with atomic_output(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
    return path


def write_text_atomic(path, text: str) -> Path:
    return write_bytes_atomic(path, text.encode("utf-8"))


def umask() -> int:
    """This process's umask, read without changing it where the system tells it (Linux)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    old = os.umask(0o022)  # elsewhere: set and restore (not thread-safe, but only a fallback)
    os.umask(old)
    return old


def file_mode() -> int:
    """The mode a new file gets under the umask (0644 under umask 022), as ``open()`` would give it."""
    return 0o666 & ~umask()


def dir_mode() -> int:
    """The mode a new folder gets under the umask (0755 under umask 022), as ``mkdir`` would give it."""
    return 0o777 & ~umask()


# --- result files: JSON, CSV tables and PNG figures, each written whole or not at all ------------------

def write_json_atomic(path, obj, sort_keys: bool = True) -> Path:
    """Write ``obj`` as indented JSON atomically."""
    return write_text_atomic(path, json.dumps(obj, indent=1, sort_keys=sort_keys, allow_nan=True) + "\n")


def _cell(v) -> str:
    """One CSV cell; floats as repr (round-trips exactly), numpy scalars as Python values."""
    np = sys.modules.get("numpy")  # a numpy scalar exists only once numpy is imported
    if np is not None and isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bytes):
        v = v.decode()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if v is None:
        return ""
    return str(v)


def rows_to_csv(columns, rows) -> str:
    """CSV text of ``rows`` (iterables of values) under the header ``columns``."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_cell(v) for v in row])
    return buf.getvalue()


def write_rows_csv(path, columns, rows) -> Path:
    """Write a CSV table (header + rows) atomically."""
    return write_text_atomic(path, rows_to_csv(columns, rows))


def write_structured_csv(path, arr) -> Path:
    """Write a numpy structured array as CSV (one column per field) atomically."""
    names = arr.dtype.names
    return write_rows_csv(path, names, (tuple(r) for r in arr.tolist()))


def read_csv(path, limit: int = MAX_TABLE_BYTES, what: str = "CSV table") -> list[dict]:
    """The rows of a CSV file as dicts of strings; a regular file of at most ``limit`` bytes
    (:class:`InputFileError` otherwise)."""
    text = read_text(path, limit, what)
    return list(csv.DictReader(io.StringIO(text, newline="")))


def save_figure_atomic(fig, path, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())
