"""Whole-or-nothing result files: CSV tables, JSON and PNG figures.

Every writer here writes to a temporary file in the target folder and moves it
into place with :func:`os.replace`, so a reader (or an interrupted run) sees the
old file or the new one, never half a file (:mod:`vga_fmu.files`: it refuses a
device or folder at the path and names a full disk).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

# the ground floor (bounded reads, atomic writes that refuse devices and name a full disk); these
# names stay importable from here
from ..files import (MAX_TABLE_BYTES, InputFileError, OutputFileError, atomic_output,  # noqa: F401
                     check_output_file, dir_mode, file_mode, open_input, read_bytes, read_text, umask,
                     write_bytes_atomic, write_text_atomic)


def write_json_atomic(path, obj, sort_keys: bool = True) -> Path:
    return write_text_atomic(path, json.dumps(obj, indent=1, sort_keys=sort_keys, allow_nan=True) + "\n")


def _cell(v) -> str:
    """One CSV cell; floats as repr (round-trips exactly), numpy scalars as Python values."""
    if isinstance(v, np.generic):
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


def write_structured_csv(path, arr: np.ndarray) -> Path:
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
