"""FMI 3.0 builds of the vga-fmu FMUs with pythonfmu3: one definition, two targets.

:func:`build_all` builds each of the twelve FMUs as an FMI 3.0 co-simulation FMU
into ``fmus/fmi3/<Name>.fmu`` (``vga-fmu build --fmi 3``, ``python build_fmus.py
--fmi 3``); the FMI 2.0 builds stay in ``fmus/<Name>.fmu``. Both are made from the
same slave classes (:mod:`vga_fmu.fmi.models`) and the same bundle
(:func:`vga_fmu.fmi.build.bundle`, with the same compiled per-step modules): the
only file that differs is the bundled ``vga_fmu/fmi/target.py``, whose
``FMI_VERSION`` this build sets to 3 (:func:`stage_target`), so the slave base is
pythonfmu3's ``Fmi3Slave`` and the variables are ``Float64``/``Boolean``. Value
references, names, units, ranges, start values and dependencies are those of the
FMI 2.0 build (:mod:`vga_fmu.fmi.modeldesc3` completes the model description from
the same declared interface).

The loader is the FMI 2.0 build's (:data:`vga_fmu.fmi.build.LOADER`: the bundle
under a private, build-hashed package name) with :data:`LOADER_FMI3` appended,
under the script name ``<module>_fmi3`` (an FMI 2.0 and an FMI 3.0 build of one
FMU in one process must not share a module in ``sys.modules``). pythonfmu3 differs
from pythonfmu 0.7 in two ways the tail handles: its binary takes the class named
of the script's first class statement that names ``Fmi3Slave`` among its bases (a text search), and it
imports the script once per process instead of re-executing it per instance, so
each new instance points the private package at its own extraction itself.

An FMU is written whole or not at all (built in a temporary folder, written atomically).
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path

from . import build as _build
from .cython_build import compiled_files, install
from .models import FMU_MODULES
from .modeldesc import rewrite
from .modeldesc3 import rewrite_xml

#: FMI 3.0 builds go to this subfolder of the FMI 2.0 output folder (fmus/fmi3/)
SUBDIR = "fmi3"
#: the FMI 3.0 loader script of FMU module ``m`` is ``m + SCRIPT_SUFFIX``
SCRIPT_SUFFIX = "_fmi3"
#: the bundled file that selects the FMI layer, and its line in the sources / in an FMI 3.0 build
TARGET_FILE = Path("fmi") / "target.py"
TARGET_LINE, TARGET_LINE3 = "FMI_VERSION = 2\n", "FMI_VERSION = 3\n"
#: the platform folder of pythonfmu3's Linux binary (FMI 3.0 platform tuple)
PLATFORM = "x86_64-linux"

LOADER_FMI3 = '''

# --- FMI 3.0 (pythonfmu3; appended by vga_fmu.fmi.build3) -----------------------
# pythonfmu3's binary takes the class of the first class statement in this file that names
# Fmi3Slave among its bases (a text search), and imports this file once per process; every instance after the first points the private
# package at its own extraction (what a re-execution of this file does above).
import pythonfmu3 as _pythonfmu3

Fmi3Slave = _pythonfmu3.Fmi3Slave
_Bundled = {name}


class {name}(_Bundled, Fmi3Slave):
    __doc__ = _Bundled.__doc__

    def __init__(self, **kwargs):
        _bundled_class()  # sys.path[0] is this instance's resources folder here
        super().__init__(**kwargs)
        # FMI 3.0 requires one independent variable: time, registered last so that every other
        # value reference is the FMI 2.0 build's; it reads the end of the last step taken
        self.time = 0.0
        self._names.append("time")
        self.register_variable(_pythonfmu3.Float64(
            "time", causality=_pythonfmu3.Fmi3Causality.independent,
            variability=_pythonfmu3.Fmi3Variability.continuous, description="Simulation time"))

    def do_step(self, current_time, step_size):
        ok = super().do_step(current_time, step_size)
        if ok:
            self.time = current_time + step_size
        return ok
'''


def default_out(fmi2_out: str | Path = _build.DEFAULT_OUT) -> Path:
    """The FMI 3.0 output folder that belongs to the FMI 2.0 folder ``fmi2_out``."""
    return Path(fmi2_out) / SUBDIR


def staged_bytes(rel: Path, data: bytes) -> bytes:
    """What this build bundles for the package file ``rel`` (relative to the package) of content ``data``:
    :data:`TARGET_FILE` with ``FMI_VERSION = 3`` (:func:`stage_target`), every other file as it is."""
    if Path(rel) == TARGET_FILE:
        return data.replace(TARGET_LINE.encode(), TARGET_LINE3.encode(), 1)
    return data


def stage_target(staged_pkg: Path) -> None:
    """Set ``FMI_VERSION = 3`` in the staged copy of ``vga_fmu/fmi/target.py`` (and nowhere else)."""
    path = Path(staged_pkg) / TARGET_FILE
    text = path.read_text()
    if text.count(TARGET_LINE) != 1:
        raise RuntimeError(f"{path}: expected exactly one line {TARGET_LINE.strip()!r} to switch to FMI 3.0")
    path.write_text(text.replace(TARGET_LINE, TARGET_LINE3))


def _installed_builder():
    """pythonfmu3's ``FmuBuilder`` from the installed package, never from an FMU's bundled copy
    (:func:`vga_fmu.fmi.build.installed_builder`)."""
    try:
        return _build.installed_builder("pythonfmu3")
    except ImportError as e:
        raise RuntimeError(f"the FMI 3.0 build needs pythonfmu3 (pip install pythonfmu3): {e}") from e


def _check_built(fmu: Path, name: str) -> None:
    """Refuse an FMU without pythonfmu3's Linux binary, its bundled ``pythonfmu3`` or the FMI 3.0 target."""
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        target = z.read(f"resources/vga_fmu/{TARGET_FILE.as_posix()}").decode() \
            if f"resources/vga_fmu/{TARGET_FILE.as_posix()}" in names else ""
    missing = [f for f in (f"binaries/{PLATFORM}/{name}.so", "resources/pythonfmu3/fmi3slave.py")
               if f not in names]
    if missing or TARGET_LINE3 not in target:
        raise RuntimeError(f"{name}: the FMI 3.0 build lacks "
                           f"{', '.join(missing) or 'the FMI 3.0 target (vga_fmu/fmi/target.py)'}: "
                           "build in a process that imports the installed pythonfmu3 (python build_fmus.py --fmi 3)")


def is_stale(fmu: Path, compiled=None) -> bool:
    """True if ``fmu`` is missing or older than what it bundles, the FMI 2.0 build or this build."""
    if _build.is_stale(fmu, compiled=compiled, staged=staged_bytes):
        return True
    here = Path(__file__)
    return fmu.stat().st_mtime < max(p.stat().st_mtime for p in (here, here.with_name("modeldesc3.py")))


def build_one(name: str, out_dir: Path, compiled=None) -> Path:
    """Build contract FMU ``name`` as FMI 3.0 into ``out_dir`` and return its path.

    ``compiled``: the compiled per-step modules and their manifest to bundle
    (:func:`vga_fmu.fmi.cython_build.compiled_files`); none: pure Python.
    """
    from ..files import write_bytes_atomic

    FmuBuilder = _installed_builder()  # build-time dependency only
    out_dir = Path(out_dir)
    module = FMU_MODULES[name]
    script_name = module + SCRIPT_SUFFIX
    files = _build.bundle()
    _build.check_relative_imports(files)
    with tempfile.TemporaryDirectory(prefix="vgafmu_build3_") as tmp:
        tmp = Path(tmp)
        staged = tmp / "vga_fmu"
        for f in files:
            dest = staged / f.relative_to(_build.PACKAGE_DIR)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dest)
        for f in compiled or ():
            shutil.copy2(f, staged / f.name)
        stage_target(staged)
        # the FMI 2.0 build's id of the same sources, marked: the bundles differ in target.py only,
        # and each build must have its own private package
        bid = _build.build_id(files + list(compiled or ())) + SCRIPT_SUFFIX
        script = tmp / f"{script_name}.py"
        script.write_text(_build.LOADER.format(name=name, module=module, script=script_name, build=bid)
                          + LOADER_FMI3.format(name=name))
        sys.modules.pop(script_name, None)
        try:
            built = FmuBuilder.build_FMU(script, dest=tmp / "out", project_files=[staged],
                                         canGetAndSetFMUState=True, canSerializeFMUState=True,
                                         canHandleVariableCommunicationStepSize=True)
        finally:  # the builder leaves nothing on sys.path, but the script's module stays imported
            while str(tmp) in sys.path:
                sys.path.remove(str(tmp))
            sys.modules.pop(script_name, None)
        _check_built(built, name)
        rewrite(built, _build.slave_class(name), xml_rewriter=rewrite_xml)
        target = out_dir / f"{name}.fmu"
        write_bytes_atomic(target, built.read_bytes())  # concurrent builds never see half a file
    return target


def build_all(out_dir: str | Path | None = None, names=None, force: bool = False,
              progress=print) -> list[Path]:
    """Build the named FMUs (default: all) as FMI 3.0 where missing or stale.

    Parameters
    ----------
    out_dir : path, optional
        Output folder (created if missing); default ``./fmus/fmi3``.
    names : iterable of str, optional
        Contract names (``VgaActuator`` ...); default all.
    force : bool
        Rebuild even if up to date.
    progress : callable
        Called with one line per FMU.
    """
    out_dir = Path(out_dir) if out_dir is not None else default_out()
    names = list(names) if names is not None else list(FMU_MODULES)
    unknown = [n for n in names if n not in FMU_MODULES]
    if unknown:
        raise ValueError(f"unknown FMU name(s): {', '.join(unknown)}; known: {', '.join(FMU_MODULES)}")
    compiled, note = compiled_files(progress)
    progress(note)
    if compiled and os.access(_build.PACKAGE_DIR, os.W_OK):
        install(compiled, _build.PACKAGE_DIR)  # the in-process library runs compiled too
    paths = []
    for name in names:
        target = out_dir / f"{name}.fmu"
        if force or is_stale(target, compiled):
            build_one(name, out_dir, compiled)
            progress(f"built {target} (FMI 3.0)")
        else:
            progress(f"up to date {target} (FMI 3.0)")
        paths.append(target)
    return paths
