"""FMU archives checked before anything trusts them: member names, sizes, the model identifier.

An FMU is a zip file from anywhere. Before the master reads or unpacks one, :func:`check_archive`
refuses, with one message naming the member or the attribute:

* a path that is not a regular file (``/dev/zero``, a FIFO: nothing is read from it);
* a member name that is absolute (``/x``, ``C:x``), holds a backslash, a NUL, or a ``..`` part, or
  repeats another member's name: it would be written outside the extraction folder, or elsewhere
  on another system;
* an archive whose declared unpacked size is more than :data:`MAX_UNPACKED_BYTES`, or that has more
  than :data:`MAX_MEMBERS` members (a zip bomb, a 2 GiB zero-filled member);
* a member that is a symbolic link (an FMU holds files and folders only; a link member with members
  under it would write through the link), or a member name that is both a file and a folder;
* a ``modelDescription.xml`` larger than :data:`MAX_MODEL_DESCRIPTION_BYTES` (refused before it is
  parsed: a model description declaring a million variables), or one with a document type
  declaration (``<!DOCTYPE``, ``<!ENTITY``: an entity bomb or an external entity; the FMI schema has
  none);
* a ``modelIdentifier`` of the co-simulation or model-exchange interface that is not a C identifier
  (FMI 2.0, section 2.2.1: it names the binary ``binaries/<platform>/<modelIdentifier>.so``; ``../../x``
  would load a shared library from outside the extraction folder).

:func:`extract` unpacks a checked archive member by member and enforces the size limit on the bytes
actually written (a member that inflates beyond what it declares is stopped there). Standard
library only.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

#: the most bytes an FMU may unpack to (the project's FMUs unpack to under 2 MB)
MAX_UNPACKED_BYTES = 1 << 30
#: the most members an FMU may have (the project's FMUs have about 60)
MAX_MEMBERS = 100_000
#: the largest modelDescription.xml read (the project's are under 100 kB; 16 MiB holds some 100 000
#: variables, a million cannot fit)
MAX_MODEL_DESCRIPTION_BYTES = 16 << 20
_S_IFMT, _S_IFLNK = 0o170000, 0o120000
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_CHUNK = 1 << 20


class ArchiveError(ValueError):
    """An FMU archive refused: the message names the file and the member or attribute."""


def _bad_name(name: str) -> str | None:
    """Why member ``name`` is unsafe, or None."""
    if "\\" in name:
        return "holds a backslash"
    if "\x00" in name:
        return "holds a NUL character"
    if name.startswith("/") or re.match(r"[A-Za-z]:", name):
        return "is an absolute path"
    if ".." in name.split("/"):
        return "has a '..' part"
    return None


def check_archive(path: str | os.PathLike) -> list[zipfile.ZipInfo]:
    """The members of the FMU at ``path`` once it is checked (see the module docstring).

    Raises
    ------
    ArchiveError
        naming ``path`` and the member or attribute refused (also for a file that is not a zip).
    """
    path = Path(path)
    if os.path.exists(path) and not os.path.isdir(path) and not os.path.isfile(path):
        raise ArchiveError(f"{path}: not a regular file (a device, FIFO or socket): refused, an FMU is a zip file")
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
            md = None
            if len(infos) <= MAX_MEMBERS and "modelDescription.xml" in z.namelist():
                info = z.getinfo("modelDescription.xml")
                if info.file_size > MAX_MODEL_DESCRIPTION_BYTES:
                    raise ArchiveError(f"{path}: member 'modelDescription.xml' declares {info.file_size} bytes, "
                                       f"more than the {MAX_MODEL_DESCRIPTION_BYTES} a model description may "
                                       "have: refused before parsing")
                md = _read_bounded(z, info, MAX_MODEL_DESCRIPTION_BYTES)
                if md is None:
                    raise ArchiveError(f"{path}: member 'modelDescription.xml' unpacks to more than "
                                       f"{MAX_MODEL_DESCRIPTION_BYTES} bytes, the most a model description may "
                                       "have: refused before parsing")
    except ArchiveError:
        raise
    except FileNotFoundError:
        raise ArchiveError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ArchiveError(f"{path}: a folder, not an FMU file") from None
    except zipfile.BadZipFile as e:
        raise ArchiveError(f"{path}: not an FMU (not a zip archive: {e})") from None
    except (zipfile.BadZipFile, OSError, RuntimeError, NotImplementedError, ValueError) as e:
        raise ArchiveError(f"{path}: not a readable FMU archive ({type(e).__name__}: {e})") from None
    if len(infos) > MAX_MEMBERS:
        raise ArchiveError(f"{path}: {len(infos)} members, more than the {MAX_MEMBERS} an FMU may have")
    seen: set[str] = set()
    files: set[str] = set()
    total = 0
    for info in infos:
        why = _bad_name(info.filename)
        if why:
            raise ArchiveError(f"{path}: member {info.filename!r} {why}: refused (it would be unpacked "
                               "outside the FMU's folder)")
        if (info.external_attr >> 16) & _S_IFMT == _S_IFLNK:
            raise ArchiveError(f"{path}: member {info.filename!r} is a symbolic link: refused (an FMU holds "
                               "files and folders only)")
        key = info.filename.rstrip("/")
        if key in seen:
            raise ArchiveError(f"{path}: member {info.filename!r} appears twice: refused")
        seen.add(key)
        if not info.is_dir():
            files.add(key)
        total += info.file_size
        if total > MAX_UNPACKED_BYTES:
            raise ArchiveError(f"{path}: member {info.filename!r} ({info.file_size} bytes unpacked) takes the "
                               f"archive beyond {MAX_UNPACKED_BYTES} bytes, the most an FMU may unpack to")
    for key in seen:  # a folder (explicit, or implied by a member under it) that is also a file
        parts = key.split("/")
        for k in range(1, len(parts)):
            parent = "/".join(parts[:k])
            if parent in files:
                raise ArchiveError(f"{path}: member {parent!r} is a file and a folder (member {key!r} lies "
                                   "under it): refused")
    if md is None:
        raise ArchiveError(f"{path}: member 'modelDescription.xml' is missing")
    if re.search(rb"<!\s*(DOCTYPE|ENTITY)", md, re.IGNORECASE):
        raise ArchiveError(f"{path}: modelDescription.xml has a document type declaration (<!DOCTYPE or "
                           "<!ENTITY: entities, an entity bomb or an external file; the FMI schema has none): "
                           "refused before parsing")
    try:
        root = ET.fromstring(md)
    except ET.ParseError as e:
        raise ArchiveError(f"{path}: modelDescription.xml is not XML ({e})") from None
    for kind in ("CoSimulation", "ModelExchange"):
        el = root.find(kind)
        if el is not None:
            ident = el.get("modelIdentifier", "")
            if not _IDENTIFIER.match(ident):
                raise ArchiveError(f"{path}: {kind} attribute modelIdentifier = {ident!r} is not a C identifier "
                                   "(FMI 2.0: it names the FMU's binary): refused")
    return infos


def _read_bounded(z: zipfile.ZipFile, info: zipfile.ZipInfo, limit: int) -> bytes | None:
    """The bytes of member ``info``, or None when it inflates beyond ``limit`` (whatever it declares)."""
    with z.open(info) as f:
        data = f.read(limit + 1)
    return None if len(data) > limit else data


def extract(path: str | os.PathLike, folder: str | os.PathLike) -> str:
    """Unpack the FMU at ``path`` into the existing folder ``folder`` after :func:`check_archive`; the
    folder as a string. The size limit holds for the bytes written, whatever the archive declares.

    Raises
    ------
    ArchiveError
        as :func:`check_archive`, or when a member unpacks to more than it declared beyond the limit.
    """
    infos = check_archive(path)
    folder = Path(folder)
    try:
        _unpack(path, infos, folder)
    except (zipfile.BadZipFile, EOFError, RuntimeError, NotImplementedError) as e:  # CRC, truncation
        raise ArchiveError(f"{path}: not a readable FMU archive ({type(e).__name__}: {e})") from None
    return str(folder)


def _unpack(path, infos, folder: Path) -> None:
    budget = MAX_UNPACKED_BYTES
    with zipfile.ZipFile(path) as z:
        for info in infos:
            target = folder.joinpath(*[p for p in info.filename.split("/") if p not in ("", ".")])
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            with z.open(info) as src, open(target, "wb") as dst:
                while True:
                    chunk = src.read(min(_CHUNK, budget + 1))
                    if not chunk:
                        break
                    budget -= len(chunk)
                    if budget < 0:
                        raise ArchiveError(f"{path}: member {info.filename!r} unpacks beyond {MAX_UNPACKED_BYTES} "
                                           "bytes, the most an FMU may unpack to: refused")
                    dst.write(chunk)
