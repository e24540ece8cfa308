"""What a sweep keeps in its output folder: the point cache (keys, entries) and the folder's marker.

A point's key hashes the point function, its values, the scenario's content and
the package's sources; an entry is ``DIR/cache/<key>.json``. :func:`check_out_dir`
refuses a folder that is not this tool's.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import time
from pathlib import Path

from .spec import Sweep

#: bump when the meaning of a cached point changes
CACHE_VERSION = 1
#: the marker of a sweep's output folder (what this tool wrote there)
MARKER = ".vga-fmu-sweep.json"


def scenario_digest(scenario: str | None) -> str | None:
    """Hash of the scenario's content: the scenario file and the wiring file it names."""
    if scenario is None:
        return None
    text = Path(scenario).read_bytes()
    h = hashlib.sha256(text)
    try:
        from ..cosim.yamlread import decode, loads

        doc = loads(decode(text))
    except ValueError:  # not (acceptable) YAML: the bytes alone are the content
        doc = None
    if isinstance(doc, dict) and isinstance(doc.get("wiring"), str):
        from ..cosim.scenario import resolve_wiring

        wiring = resolve_wiring(doc["wiring"], Path(scenario).resolve().parent)
        if wiring.is_file():
            h.update(wiring.read_bytes())
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def code_digest() -> str:
    """Hash of the vga_fmu package's sources (Python and YAML): the model, the FMUs' code, the master.

    Part of every cache key, so that a changed model never reuses results of the
    old one (at the price of rerunning a sweep after any change to the package).
    """
    root = Path(__file__).resolve().parent.parent  # the vga_fmu package
    h = hashlib.sha256()
    for f in sorted(p for ext in ("*.py", "*.yaml") for p in root.rglob(ext) if "__pycache__" not in p.parts):
        h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def point_key(sweep: Sweep, values: dict, digest: str | None) -> str:
    """Cache key of one point: hash of the point function, the values, the scenario content and the code."""
    blob = json.dumps({"cache": CACHE_VERSION, "point": sweep.point, "values": values, "scenario": digest,
                       "code": code_digest()}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


#: what a cache entry holds for a non-finite metric (JSON has no NaN or infinity): the sweep writes
#: these strings, and reads back only these, as the floats they stand for
NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def encode_metrics(metrics: dict) -> dict:
    """Metrics as a cache entry holds them: finite floats as numbers, the others as :data:`NONFINITE` strings."""
    out = {}
    for k, v in metrics.items():
        out[k] = v if math.isfinite(v) else ("nan" if math.isnan(v) else "inf" if v > 0 else "-inf")
    return out


def read_entry(path: Path, key: str, values: dict, metric_names=None):
    """The metrics of the cache entry ``path`` if it is usable, else None; and what is wrong with it.

    An entry is used only if it is a JSON object with this point's key and values and a ``metrics``
    object holding every one of ``metric_names`` (default: at least one metric) as a finite number
    or one of the :data:`NONFINITE` markers the sweep itself writes. Returns ``(metrics, None)``,
    ``(None, None)`` when there is no entry, or ``(None, problem)``.
    """
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None, None
    except OSError as e:
        return None, f"cannot be read ({e.strerror or e})"
    try:
        d = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return None, "is not JSON"
    if not isinstance(d, dict):
        return None, f"is not a JSON object (a {type(d).__name__})"
    if d.get("key") != key:
        return None, "is the entry of another point (its key differs)"
    if d.get("values") != values:
        return None, "holds other values than the point's"
    m = d.get("metrics")
    if not isinstance(m, dict) or not m:
        return None, "has no metrics object"
    names = list(metric_names) if metric_names is not None else list(m)
    out = {}
    for n in names:
        if n not in m:
            return None, f"has no metric {n!r}"
        v = m[n]
        if isinstance(v, str) and v in NONFINITE:
            out[n] = NONFINITE[v]
        elif isinstance(v, bool) or not isinstance(v, (int, float)):
            return None, f"metric {n!r} is not a number ({json.dumps(v)[:40]})"
        elif not math.isfinite(v):
            return None, f"metric {n!r} is {v} (the sweep writes a non-finite metric as \"{v}\" text)"
        else:
            out[n] = float(v)
    return out, None


class OutputError(ValueError):
    """A sweep output folder that must not or cannot be written."""


def check_out_dir(out_dir, sweep_name: str | None = None) -> None:
    """Refuse an output folder that holds what this tool did not write, another sweep's, or that cannot be written.

    A sweep writes ``sweep.csv``, ``sweep.png``, ``cache/`` and its marker :data:`MARKER` into the
    folder. A folder with the marker is this tool's, and (given ``sweep_name``) must name that sweep:
    a folder of another sweep is refused; an older one without the marker is accepted if it holds
    ``cache/`` with point files only and nothing else but those names; any other non-empty folder is
    refused.
    """
    import re

    out_dir = Path(out_dir)
    if out_dir.is_symlink() or (out_dir.exists() and not out_dir.is_dir()):
        raise OutputError(f"output folder {out_dir} exists and is not a folder")
    if out_dir.is_dir():
        try:
            entries = {p.name: p for p in out_dir.iterdir()}
        except OSError as e:
            raise OutputError(f"cannot read the output folder {out_dir}: {e.strerror or e}") from None
        if entries and MARKER not in entries:
            own = {"sweep.csv", "sweep.png", "report.html", "cache"}
            point = re.compile(r"^(\.)?[0-9a-f]{24}\.json(\.[A-Za-z0-9_]+\.tmp)?$|^\.probe-[0-9]+$")
            # a sweep starting now in this folder: its marker half written (vga_fmu.files.atomic_output)
            starting = re.compile(rf"^\.{re.escape(MARKER)}\.[A-Za-z0-9_]+\.tmp$")
            foreign = [n + ("/" if p.is_dir() else "") for n, p in entries.items()
                       if (n not in own and not starting.match(n)) or (n == "cache") != p.is_dir()
                       or p.is_symlink()]
            cache = entries.get("cache")
            if not foreign and (cache is None or not cache.is_dir()):
                foreign = sorted(entries)  # an older sweep folder always has its cache/
            elif not foreign:
                foreign += [f"cache/{q.name}" for q in cache.iterdir() if not point.match(q.name)]
            if foreign:
                raise OutputError(
                    f"output folder {out_dir} holds files this tool did not write "
                    f"({', '.join(sorted(foreign)[:5])}{', ...' if len(foreign) > 5 else ''}): a sweep writes "
                    f"sweep.csv, sweep.png, report.html and cache/ there, so it refuses: choose another --out or empty it")
        if MARKER in entries and sweep_name is not None:
            other = marker_sweep(out_dir)
            if other != sweep_name:
                what = f"the sweep {other!r}" if other else "a sweep folder whose marker cannot be read"
                raise OutputError(f"output folder {out_dir} holds {what} ({MARKER}), not {sweep_name!r}: a second "
                                  f"sweep would replace its table: choose another --out, or delete the folder")
    try:
        (out_dir / "cache").mkdir(parents=True, exist_ok=True)
        os.close(os.open(out_dir / "cache" / f".probe-{os.getpid()}", os.O_CREAT | os.O_WRONLY, 0o600))
        os.remove(out_dir / "cache" / f".probe-{os.getpid()}")
    except OSError as e:
        raise OutputError(f"cannot write the output folder {out_dir}: {e.strerror or e}") from None


def marker_sweep(out_dir) -> str | None:
    """The name of the sweep the folder's marker names, or None if there is none or it cannot be read."""
    try:
        d = json.loads((Path(out_dir) / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return d.get("sweep") if isinstance(d, dict) and isinstance(d.get("sweep"), str) else None


class FolderLock:
    """An exclusive lock on a sweep's output folder for the time a sweep writes it (POSIX ``flock``).

    A second sweep into the same folder at the same time is refused with an :class:`OutputError`
    naming the sweep that holds it. The kernel releases the lock when the holder ends (even
    ``kill -9``). Where ``fcntl`` does not exist (Windows) the folder is not locked.
    """

    #: how long the refused sweep waits for the holder's marker to name it in the message [s]
    NAME_WAIT = 2.0

    def __init__(self, out_dir, sweep_name: str):
        self.out_dir, self.fd = Path(out_dir), None
        try:
            import fcntl
        except ImportError:
            return
        fd = os.open(self.out_dir, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            other = marker_sweep(self.out_dir)
            t_end = time.monotonic() + self.NAME_WAIT
            while other is None and time.monotonic() < t_end:  # the holder writes its marker just after
                time.sleep(0.05)
                other = marker_sweep(self.out_dir)
            who = f"the sweep {other!r}" if other else "another sweep"
            raise OutputError(f"output folder {self.out_dir} is being written by {who} running now "
                              f"(this is {sweep_name!r}): choose another --out, or wait for it to end") from None
        self.fd = fd

    def release(self):
        if self.fd is not None:
            os.close(self.fd)  # closing the descriptor releases the lock
            self.fd = None
