"""Result folders: what may be replaced, checked before a run, and the leftovers of killed runs.

A run writes its files into a temporary folder beside the output folder and
then renames it into place (:mod:`vga_fmu.cosim.run`). So that this can never
delete a file of the user's:

* every result folder carries a manifest, :data:`MANIFEST`, listing the files
  the run wrote; an existing output folder is replaced only if it is empty or
  holds exactly the files of such a manifest (or, from before manifests, of
  its ``summary.json``'s ``files`` list). Anything else is refused, naming
  what is there;
* the folder (its parent, created if needed) must be writable: checked before
  anything runs;
* temporary folders are named ``.<name>.tmp-<pid>-*`` and ``.<name>.old-<pid>-*``
  and hold a marker :data:`PARTIAL` with the owner's pid and host; one whose
  owner is gone (a killed run) is removed by the next run writing beside it.
  Nothing else is ever removed.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import socket
import tempfile
from pathlib import Path

#: the manifest file of a result folder
MANIFEST = ".vga-fmu-result.json"
#: the marker of a temporary folder of a run in progress
PARTIAL = ".vga-fmu-partial.json"
#: names a run writes (results.csv, summary.json, report.html, the plots, the manifest)
_RUN_FILE = re.compile(r"^(results\.csv|summary\.json|report\.html|[A-Za-z0-9_.-]+\.png|\.vga-fmu-result\.json)$")


class OutputError(ValueError):
    """An output folder that must not be (or cannot be) written."""


def _listed(out_dir: Path) -> set | None:
    """The files the manifest of ``out_dir`` says a run wrote (None: no manifest of ours)."""
    for name, key in ((MANIFEST, "files"), ("summary.json", "files")):
        f = out_dir / name
        if not f.is_file() or f.is_symlink():
            continue
        try:
            d = json.loads(f.read_text())
        except (OSError, ValueError, UnicodeDecodeError):
            continue
        if name == MANIFEST and d.get("written_by") != "vga-fmu run":
            continue
        files = d.get(key) if isinstance(d, dict) else None
        if isinstance(files, list) and all(isinstance(x, str) for x in files):
            return set(files) | {name}
    return None


def check_out_dir(out_dir: Path) -> None:
    """Refuse an output folder that holds anything a run did not write, or that cannot be written.

    Called before anything runs. Creates the missing parent folders.
    """
    out_dir = Path(out_dir)
    if out_dir.name in ("", ".", ".."):
        raise OutputError(f"output folder {out_dir}: name a folder of its own (a run replaces it whole), "
                          f"not '.', '..' or '/'")
    try:
        here = Path.cwd().resolve()
        if out_dir.resolve() == here or out_dir.resolve() in here.parents:
            raise OutputError(f"output folder {out_dir} is the working folder or holds it: name a folder "
                              f"of its own (a run replaces it whole)")
    except OSError:
        pass
    if out_dir.is_symlink():
        raise OutputError(f"output folder {out_dir} is a symbolic link: name the folder itself")
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output folder {out_dir} exists and is not a folder (a run replaces it whole)")
    if out_dir.is_dir():
        try:
            entries = list(out_dir.iterdir())
        except OSError as e:
            raise OutputError(f"cannot read the output folder {out_dir}: {e.strerror or e}") from None
        if entries:
            listed = _listed(out_dir)
            foreign = [p.name + ("/" if p.is_dir() else "") for p in entries
                       if listed is None or p.name not in listed or not _RUN_FILE.match(p.name)
                       or not p.is_file() or p.is_symlink()]
            if foreign:
                raise OutputError(
                    f"output folder {out_dir} holds files this tool did not write "
                    f"({', '.join(sorted(foreign)[:5])}{', ...' if len(foreign) > 5 else ''}); a run replaces "
                    f"the folder whole, so it refuses: choose another --out or empty it")
    parent = out_dir.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        probe = tempfile.mkdtemp(prefix=f".{out_dir.name}.probe-", dir=parent)
        os.rmdir(probe)
    except OSError as e:
        raise OutputError(f"cannot write the output folder {out_dir}: {e.strerror or e} "
                          f"(creating a folder in {parent})") from None


def check_marked_folder(out_dir, marker: str, written_by: str, option: str = "-o") -> set:
    """For a command that writes files into a folder (not a whole folder, as a run does): refuse a
    folder that holds anything but the files listed by its ``marker`` (written by ``written_by``);
    the names it lists (empty: a new or empty folder). Creates nothing."""
    out_dir = Path(out_dir)
    if out_dir.is_symlink():
        raise OutputError(f"output folder {out_dir} is a symbolic link: name the folder itself")
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output folder {out_dir} exists and is not a folder")
    if not out_dir.is_dir():
        return set()
    try:
        entries = list(out_dir.iterdir())
    except OSError as e:
        raise OutputError(f"cannot read the output folder {out_dir}: {e.strerror or e}") from None
    listed: set = set()
    m = out_dir / marker
    if m.is_file() and not m.is_symlink():
        from ..files import MAX_JSON_BYTES, read_text

        try:
            d = json.loads(read_text(m, MAX_JSON_BYTES, "marker"))
            if isinstance(d, dict) and d.get("written_by") == written_by and isinstance(d.get("files"), list):
                listed = {x for x in d["files"] if isinstance(x, str)}
        except (OSError, ValueError, UnicodeDecodeError):
            listed = set()
    foreign = [p.name + ("/" if p.is_dir() else "") for p in entries
               if not (p.name == marker and listed) and (p.name not in listed or not p.is_file() or p.is_symlink())]
    if foreign:
        raise OutputError(f"output folder {out_dir} holds files {written_by} did not write "
                          f"({', '.join(sorted(foreign)[:5])}{', ...' if len(foreign) > 5 else ''}); it writes "
                          f"only into an empty folder or one it wrote: choose another {option} or empty it")
    return listed


def write_marker(out_dir, marker: str, written_by: str, files) -> Path:
    """Record the files ``written_by`` wrote into ``out_dir`` (see :func:`check_marked_folder`)."""
    from ..files import write_text_atomic

    return write_text_atomic(Path(out_dir) / marker, json.dumps(
        {"written_by": written_by, "files": sorted(set(files))}, indent=1) + "\n")


def make_temp(out_dir: Path, kind: str = "tmp") -> Path:
    """A temporary folder beside ``out_dir`` marked with this process (see the module docstring)."""
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.{kind}-{os.getpid()}-", dir=out_dir.parent))
    (tmp / PARTIAL).write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname()}) + "\n")
    return tmp


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    except OSError:
        return True
    return True


def clean_stale(out_dir: Path) -> list[Path]:
    """Remove the temporary folders of killed runs beside ``out_dir``; the paths removed.

    Only folders named like :func:`make_temp`'s, owned by this user, whose
    marker names this host and a pid that no longer runs.
    """
    out_dir = Path(out_dir)
    pat = re.compile(rf"^\.{re.escape(out_dir.name)}\.(tmp|old)-(\d+)-[A-Za-z0-9_]+$")
    removed = []
    try:
        entries = list(out_dir.parent.iterdir())
    except OSError:
        return removed
    host = socket.gethostname()
    for p in entries:
        m = pat.match(p.name)
        if not m or p.is_symlink() or not p.is_dir():
            continue
        pid = int(m.group(2))
        try:
            if p.stat().st_uid != os.getuid() or pid_alive(pid):
                continue
            if (p / PARTIAL).is_file():  # a run's files being written
                marker = json.loads((p / PARTIAL).read_text())
                if marker.get("pid") != pid or marker.get("host") != host:
                    continue
            elif _listed(p) is None or any(not _RUN_FILE.match(q.name) for q in p.iterdir()):
                continue  # not provably a result of this tool
        except (OSError, ValueError, UnicodeDecodeError, AttributeError):
            continue
        if m.group(1) == "old" and not out_dir.exists():
            os.replace(p, out_dir)  # killed between the two renames: the previous result goes back
            continue
        shutil.rmtree(p, ignore_errors=True)
        removed.append(p)
    return removed
