"""Build the vga-fmu FMUs, FMI 2.0 (pythonfmu) or FMI 3.0 (pythonfmu3), and complete their model descriptions.

:func:`build_all` is the one entry point (``python build_fmus.py`` and
``vga-fmu build`` call it; ``fmi=3`` for FMI 3.0). One builder makes both
versions from the same slave classes and the same bundle: what differs (the
builder package and its slave base, the binary's platform folder, the
model-description completion, the default folder, the staged
``fmi/target.py``, the loader's tail) is one :class:`FmiTarget` row per
version in :data:`TARGETS`. Each FMU bundles, under ``resources/vga_fmu/``,
the package modules that the FMU scripts import (found by following the
imports, :func:`bundle_files`), so it needs nothing from the host but a Python
interpreter, and it is rebuilt only when one of those files changes.

Isolation (docs/model.md, "FMU semantics"). pythonfmu FMUs share one
interpreter and one ``sys.modules`` (PythonFMU issue #228): imported as
``vga_fmu``, the first FMU's bundle would serve every later FMU (and fail once
its extraction folder is deleted, as ``fmpy.simulate_fmu`` does), and a host's
own ``vga_fmu`` would serve them all. So the script pythonfmu loads is a small
generated loader (:data:`LOADER`): it imports the bundled package from the
FMU's ``resources/vga_fmu`` under a private name, ``_vga_fmu_<build id>``
(:func:`build_id`, the hash of the bundle; ``_py`` appended when
``VGA_FMU_PURE_PYTHON`` asks for the sources), and hands pythonfmu the slave
class from there. FMUs of one build are the same code byte for byte and share
that package; a later one points its (sub)package paths at its own folder, so
modules not imported yet come from a folder that exists. Every bundled module
imports its siblings relatively, so the whole bundle runs under that name;
:func:`check_relative_imports` refuses a build that would reach out to a
global ``vga_fmu``. pythonfmu re-executes the loader at every instantiation.

An FMU is written whole or not at all (built in a temporary folder, moved in).
"""

from __future__ import annotations

import ast
import hashlib
import importlib
import os
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .cython_build import compiled_files, install, member
from .models import FMU_MODULES, slave_class
from .modeldesc import rewrite, rewrite_xml, rewrite_xml3

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # .../vga_fmu
MODELS_DIR = Path(__file__).resolve().parent / "models"
DEFAULT_OUT = Path.cwd() / "fmus"


def _module_file(module: str) -> Path | None:
    """File of ``vga_fmu.x.y`` inside the package (module or package), or None."""
    parts = module.split(".")[1:]
    base = PACKAGE_DIR.joinpath(*parts)
    for cand in (base.with_suffix(".py"), base / "__init__.py"):
        if cand.is_file():
            return cand
    return None


_IMPORTS: dict[tuple, frozenset] = {}  # (path, mtime, size) -> _imports(path): a master run asks per FMU


def _imports(path: Path) -> frozenset:
    """Absolute names of the vga_fmu modules that the file ``path`` imports (cached per file version)."""
    st = path.stat()
    key = (path, st.st_mtime_ns, st.st_size)
    found = _IMPORTS.get(key)
    if found is None:
        found = _IMPORTS[key] = frozenset(_parse_imports(path))
    return found


def _parse_imports(path: Path) -> set[str]:
    here = ["vga_fmu"] + list(path.relative_to(PACKAGE_DIR).parts[:-1])  # its package
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "vga_fmu"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] == "vga_fmu":
                found.add(mod)
                found |= {f"{mod}.{a.name}" for a in node.names}  # "from pkg import module"
    return found


def bundle_files(name: str) -> list[Path]:
    """The package files FMU ``name`` needs: its script, what it imports, transitively,
    and the ``__init__.py`` of every package on the way."""
    todo = [MODELS_DIR / f"{FMU_MODULES[name]}.py"]
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        parent = path.parent
        while parent != PACKAGE_DIR.parent:  # the packages containing it
            init = parent / "__init__.py"
            if init.is_file() and init not in seen:
                todo.append(init)
            parent = parent.parent
        for mod in _imports(path):
            f = _module_file(mod)
            if f is not None and f not in seen:
                todo.append(f)
    return sorted(seen)


LOADER = '''"""FMU loader of {name} (generated by vga_fmu.fmi.build; do not edit).

Imports the vga_fmu bundled in this FMU's resources folder under a private
package name, so that this instance runs its own bundled code whatever the host
or other FMUs imported before (docs/model.md, "FMU semantics").
"""
import importlib as _importlib
import importlib.util as _util
import os as _os
import sys as _sys

_BUILD = "{build}"


def _resources():
    # pythonfmu puts this instance's resources folder first on sys.path just
    # before it (re-)executes this file; __file__ is that of the first import
    for cand in (_sys.path[0] if _sys.path else "", _os.path.dirname(_os.path.abspath(globals().get("__file__", "")))):
        if _os.path.isfile(_os.path.join(cand, "{script}.py")) and _os.path.isdir(_os.path.join(cand, "vga_fmu")):
            return _os.path.realpath(cand)
    raise ImportError("{name}: cannot find the FMU resources folder with the bundled vga_fmu")


def _bundled_class():
    res = _resources()
    pkg = _os.path.join(res, "vga_fmu")
    # one private package per build (the bundle's hash) and path (VGA_FMU_PURE_PYTHON): FMUs of
    # one build are byte for byte the same code, so their instances share it
    pure = _os.environ.get("VGA_FMU_PURE_PYTHON", "") not in ("", "0")
    alias = "_vga_fmu_" + _BUILD + ("_py" if pure else "")
    if alias not in _sys.modules:
        spec = _util.spec_from_file_location(alias, _os.path.join(pkg, "__init__.py"),
                                             submodule_search_locations=[pkg])
        module = _util.module_from_spec(spec)
        _sys.modules[alias] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del _sys.modules[alias]
            raise
    else:
        # modules not imported yet come from this extraction: the first one's folder may be gone
        for name, mod in list(_sys.modules.items()):
            if (name == alias or name.startswith(alias + ".")) and hasattr(mod, "__path__"):
                mod.__path__ = [_os.path.join(pkg, *name.split(".")[1:])]
        relocate = getattr(_sys.modules.get(alias + ".compiled"), "relocate", None)
        if relocate is not None:
            relocate(alias, pkg)
    return getattr(_importlib.import_module(alias + ".fmi.models.{module}"), "{name}")


# pythonfmu 0.7 releases one reference to this module's globals that it never
# took at every instantiation (findClass, PySlaveInstance.cpp: Py_DECREF of the
# borrowed PyModule_GetDict); without this the dict is freed after a few
# instances and the process crashes then or at exit. One reference per
# execution (pythonfmu executes this file once per instantiation) makes up for it.
globals().setdefault("_refs_for_pythonfmu", []).append(globals())

# bound in the module too: pythonfmu takes the class from the module object
{name} = globals()["{name}"] = _bundled_class()
'''


def check_relative_imports(files) -> None:
    """Refuse bundled files that import ``vga_fmu`` by its global name (see the module docstring)."""
    bad = []
    for path in (f for f in files if str(f).endswith(".py")):
        for node in ast.walk(ast.parse(Path(path).read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level else [])
            bad += [f"{Path(path).relative_to(PACKAGE_DIR)}:{node.lineno}: import of {n}"
                    for n in names if n.split(".")[0] == "vga_fmu"]
    if bad:
        raise ValueError("bundled modules must import vga_fmu modules relatively (the FMU loads its "
                         "bundle under a private name):\n  " + "\n  ".join(bad))


def build_id(files) -> str:
    """Hash of the bundled sources (it names the private package together with the folder)."""
    h = hashlib.sha1()
    for f in sorted(files):
        f = Path(f)
        rel = f.relative_to(PACKAGE_DIR) if f.is_relative_to(PACKAGE_DIR) else f.name
        h.update(str(rel).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def bundle() -> list[Path]:
    """What every FMU bundles: the union of :func:`bundle_files` over all FMUs, with the
    ``.pxd`` beside any of them (part of the sources of the compiled modules)."""
    files = set().union(*(bundle_files(n) for n in FMU_MODULES))
    files |= {f.with_suffix(".pxd") for f in files if f.with_suffix(".pxd").is_file()}
    return sorted(files)


#: appended to :data:`LOADER` in the FMI 3.0 build (script ``<module>_fmi3``: an FMI 2.0 and an FMI 3.0
#: build of one FMU in one process must not share a module). pythonfmu3 differs from pythonfmu 0.7 in
#: two ways it handles: its binary takes the class of the script's first class statement naming
#: ``Fmi3Slave`` among its bases (a text search), and it imports the script once per process instead
#: of re-executing it per instance, so each new instance points the private package at its own extraction.
LOADER_FMI3 = '''

# --- FMI 3.0 (pythonfmu3; appended by the FMI 3.0 build) -----------------------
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

#: the bundled file that selects the FMI layer (:mod:`vga_fmu.fmi.target`), and its line in the sources
TARGET_FILE = Path("fmi") / "target.py"
SOURCE_TARGET_LINE = "FMI_VERSION = 2\n"


@dataclass(frozen=True)
class FmiTarget:
    """What differs between the FMI 2.0 and the FMI 3.0 build of one FMU; everything else
    (bundle, loader, staging, staleness, reproducible archive, atomic write) is :func:`build_one`'s.

    Both builds bundle the same sources; the only file that differs is the staged
    ``vga_fmu/fmi/target.py``, whose ``FMI_VERSION`` line is set to :attr:`version`
    (:meth:`stage`), so the slave base is pythonfmu's ``Fmi2Slave`` or pythonfmu3's ``Fmi3Slave``.
    """

    version: int
    #: the pythonfmu package whose ``FmuBuilder`` builds it, and the slave base file it bundles
    builder: str
    slave_file: str
    #: the platform folder of the binary it gets (FMI 2.0 platform name, FMI 3.0 platform tuple)
    platform: str
    #: keywords of ``FmuBuilder.build_FMU``
    options: tuple
    #: the model-description completion ``(xml, slave class, content digest) -> xml``
    rewrite_xml: Callable
    #: below the FMI 2.0 output folder: where these builds go by default ("": that folder)
    subdir: str = ""
    #: appended to the loader script's module name and to the build id (one private package per build)
    suffix: str = ""
    #: appended to :data:`LOADER` (formatted with the FMU name)
    loader_tail: str = ""
    #: the FMU gets ``documentation/index.html`` (:mod:`vga_fmu.fmi.fmudoc`)
    documentation: bool = False
    #: what ``python build_fmus.py`` needs to build it
    command: str = "python build_fmus.py"

    @property
    def label(self) -> str:
        return f"FMI {self.version}.0"

    @property
    def target_line(self) -> str:
        return f"FMI_VERSION = {self.version}\n"

    def default_out(self, fmi2_out: str | Path = DEFAULT_OUT) -> Path:
        """The output folder of these builds that belongs to the FMI 2.0 folder ``fmi2_out``."""
        return Path(fmi2_out) / self.subdir if self.subdir else Path(fmi2_out)

    def staged_bytes(self, rel: Path, data: bytes) -> bytes:
        """What this build bundles for the package file ``rel`` (relative to the package) of content ``data``:
        :data:`TARGET_FILE` with its ``FMI_VERSION`` line set to this version, every other file as it is."""
        if Path(rel) == TARGET_FILE:
            return data.replace(SOURCE_TARGET_LINE.encode(), self.target_line.encode(), 1)
        return data

    def stage(self, staged_pkg: Path) -> None:
        """Set the ``FMI_VERSION`` line in the staged copy of ``vga_fmu/fmi/target.py`` (and nowhere else)."""
        path = Path(staged_pkg) / TARGET_FILE
        text = path.read_text()
        if text.count(SOURCE_TARGET_LINE) != 1:
            raise RuntimeError(f"{path}: expected exactly one line {SOURCE_TARGET_LINE.strip()!r} to set "
                               f"the FMI version to {self.version}")
        path.write_text(text.replace(SOURCE_TARGET_LINE, self.target_line))


#: FMI version -> its :class:`FmiTarget`
TARGETS: dict[int, FmiTarget] = {
    2: FmiTarget(2, "pythonfmu", "fmi2slave.py", "linux64",
                 (("canGetAndSetFMUstate", True), ("canSerializeFMUstate", True)),
                 rewrite_xml, documentation=True),
    3: FmiTarget(3, "pythonfmu3", "fmi3slave.py", "x86_64-linux",
                 (("canGetAndSetFMUState", True), ("canSerializeFMUState", True),
                  ("canHandleVariableCommunicationStepSize", True)),
                 rewrite_xml3, subdir="fmi3", suffix="_fmi3", loader_tail=LOADER_FMI3,
                 command="python build_fmus.py --fmi 3"),
}


def fmi_target(fmi: int = 2) -> FmiTarget:
    """The :class:`FmiTarget` of FMI version ``fmi`` (2 or 3)."""
    try:
        return TARGETS[int(fmi)]
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"FMI version {fmi!r}: the builds are FMI 2 or 3") from None


def default_out(fmi: int = 2, fmi2_out: str | Path = DEFAULT_OUT) -> Path:
    """The default output folder of the FMI ``fmi`` builds (``./fmus``, ``./fmus/fmi3``)."""
    return fmi_target(fmi).default_out(fmi2_out)


def is_stale(fmu: Path, name: str | None = None, compiled=None, staged=None, fmi: int = 2) -> bool:
    """True if ``fmu`` is missing, older than any file it bundles or than the build itself, or bundles
    sources that differ from the package's as the FMI ``fmi`` build stages them (:func:`bundle_differs`:
    an edit that kept an old mtime; ``staged``: instead of the target's
    :meth:`FmiTarget.staged_bytes`, as for :func:`bundle_differs`)."""
    if not fmu.exists():
        return True
    here = Path(__file__)
    inputs = bundle() + [here, here.with_name("modeldesc.py"), here.with_name("fmudoc.py")] + list(compiled or ())
    inputs += sorted((PACKAGE_DIR / "contract" / "data").glob("*.json"))  # the contract it claims
    return (fmu.stat().st_mtime < max(p.stat().st_mtime for p in inputs)
            or bundle_differs(fmu, staged or fmi_target(fmi).staged_bytes))


def bundle_differs(fmu: Path, staged=None) -> bool:
    """True if the FMU's bundled package sources are not byte for byte the package's :func:`bundle`.

    Staleness by content: ``cp -p``, ``tar x`` and ``rsync -t`` keep an edited file's old mtime.
    ``staged``: a function ``(path relative to the package, bytes) -> bytes`` giving what a build
    bundles for a source file (the FMI 3.0 build's ``fmi/target.py``); default the file as it is.
    """
    import zipfile

    files = bundle()
    try:
        with zipfile.ZipFile(fmu) as z:
            bundled = {n for n in z.namelist() if n.startswith("resources/vga_fmu/") and n.endswith((".py", ".pxd"))}
            for f in files:
                member = "resources/vga_fmu/" + f.relative_to(PACKAGE_DIR).as_posix()
                data = f.read_bytes() if staged is None else staged(f.relative_to(PACKAGE_DIR), f.read_bytes())
                if member not in bundled or z.read(member) != data:
                    return True
    except (zipfile.BadZipFile, OSError, KeyError):
        return True
    return len(bundled) != len(files)


def installed_builder(package: str = "pythonfmu"):
    """pythonfmu's ``FmuBuilder`` from the installed pythonfmu, never from an FMU's bundled copy
    (``package="pythonfmu3"``: the same for the FMI 3.0 build).

    A process that loaded one of these FMUs before it had imported pythonfmu
    itself (a master run, a test) has the FMU's bundled ``pythonfmu`` in
    ``sys.modules``, whose folder holds no binaries and may be deleted; the
    builder copies its binaries and Python files from its own folder. Such a
    copy is dropped from ``sys.modules`` so that the installed one is imported
    (the loaded FMUs keep the classes they have).
    """
    pkg = importlib.import_module(package)
    if not (Path(pkg.__file__).parent / "resources" / "binaries").is_dir():
        for k in [k for k in sys.modules if k == package or k.startswith(package + ".")]:
            del sys.modules[k]
        importlib.invalidate_caches()
    return importlib.import_module(f"{package}.builder").FmuBuilder


def _check_built(fmu: Path, name: str, target: FmiTarget) -> None:
    """Refuse an FMU without its builder's binary, its bundled builder package or the staged FMI target.

    pythonfmu's (and pythonfmu3's) builder copies the binary and the package from the folder of the
    one that is imported; in a process where that is an FMU's bundled copy (a host that had no
    pythonfmu of its own when it loaded an FMU) the folder is an extraction folder, maybe deleted,
    and the FMU would come out without them.
    """
    import zipfile

    member = f"resources/vga_fmu/{TARGET_FILE.as_posix()}"
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        staged = z.read(member).decode() if member in names else ""
    missing = [f for f in (f"binaries/{target.platform}/{name}.so", f"resources/{target.builder}/{target.slave_file}")
               if f not in names]
    if target.target_line not in staged:
        missing.append(f"the {target.label} target (vga_fmu/{TARGET_FILE.as_posix()})")
    if missing:
        pkg = sys.modules.get(target.builder)
        where = f" ({target.builder} is imported from {Path(pkg.__file__).parent})" if pkg is not None else ""
        raise RuntimeError(f"{name}: the {target.label} build lacks {', '.join(missing)}{where}; build in a "
                           f"process that imports the installed {target.builder} ({target.command})")


def _set_aside(build: str) -> dict:
    """Take the private package of build ``build`` (both paths) out of ``sys.modules``; what was there.

    A process that loaded an FMU of this very build (the pure-Python path gives one build id for the
    same sources) has its bundle there, whose slave classes derive from the FMU's bundled
    ``Fmi2Slave``: the builder's loader would find them instead of the staged copy, and pythonfmu's
    builder, comparing with the installed ``Fmi2Slave``, would find "no child class of Fmi2Slave".
    """
    names = [k for k in sys.modules if any(k == a or k.startswith(a + ".")
                                           for a in (f"_vga_fmu_{build}", f"_vga_fmu_{build}_py"))]
    return {k: sys.modules.pop(k) for k in names}


def build_one(name: str, out_dir: Path, compiled=None, fmi: int = 2) -> Path:
    """Build contract FMU ``name`` as FMI ``fmi`` (2 or 3) into ``out_dir`` and return its path.

    ``compiled``: the compiled per-step modules and their manifest to bundle
    (:func:`vga_fmu.fmi.cython_build.compiled_files`); none: pure Python.
    """
    target = fmi_target(fmi)
    try:
        FmuBuilder = installed_builder(target.builder)  # build-time dependency only
    except ImportError as e:
        raise RuntimeError(f"the {target.label} build needs {target.builder} (pip install {target.builder}): "
                           f"{e}") from e
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    module = FMU_MODULES[name]
    script_name = module + target.suffix
    files = bundle()
    check_relative_imports(files)
    with tempfile.TemporaryDirectory(prefix="vgafmu_build_") as tmp:
        tmp = Path(tmp)
        staged = tmp / "vga_fmu"
        for f in files:
            dest = staged / f.relative_to(PACKAGE_DIR)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dest)
        for f in compiled or ():
            shutil.copy2(f, staged / member(f))
        target.stage(staged)
        # the bundles of the two versions differ in target.py only: the suffix gives each build
        # its own private package
        build = build_id(files + list(compiled or ())) + target.suffix
        script = tmp / f"{script_name}.py"  # the loader, beside the bundle as in resources/
        script.write_text(LOADER.format(name=name, module=module, script=script_name, build=build)
                          + target.loader_tail.format(name=name))
        sys.modules.pop(script_name, None)  # a loaded FMU's loader of that name: the builder imports by name
        aside = _set_aside(build)
        try:
            built = FmuBuilder.build_FMU(script, dest=tmp / "out", project_files=[staged], **dict(target.options))
        finally:  # the builder may leave the script's folder on sys.path, and the script's module
            while str(tmp) in sys.path:
                sys.path.remove(str(tmp))
            sys.modules.pop(script_name, None)
            _set_aside(build)  # the staged copy's modules (its folder is deleted next)
            sys.modules.update(aside)
        _check_built(built, name, target)
        rewrite(built, slave_class(name), xml_rewriter=target.rewrite_xml)
        if target.documentation:
            from .fmudoc import add_documentation  # documentation/index.html from the completed description

            add_documentation(built, slave_class(name))
        out = out_dir / f"{name}.fmu"
        from ..files import atomic_output

        # atomic: concurrent builds never see half a file; a full disk is one message naming the FMU
        with atomic_output(out) as tmp_out:
            shutil.copyfile(built, tmp_out)
    return out


def build_all(out_dir: str | Path | None = None, names=None, force: bool = False,
              progress=print, fmi: int = 2) -> list[Path]:
    """Build the named FMUs (default: all) as FMI ``fmi`` (2 or 3) where missing or stale.

    Parameters
    ----------
    out_dir : path, optional
        Output folder (created if missing); default :func:`default_out` (``./fmus``, ``./fmus/fmi3``).
    names : iterable of str, optional
        Contract names (``VgaKinematics`` ...); default all.
    force : bool
        Rebuild even if up to date.
    progress : callable
        Called with one line per FMU.
    fmi : int
        FMI version, 2 (default) or 3.
    """
    target = fmi_target(fmi)
    out_dir = Path(out_dir) if out_dir is not None else target.default_out()
    names = list(names) if names is not None else list(FMU_MODULES)
    unknown = [n for n in names if n not in FMU_MODULES]
    if unknown:
        raise ValueError(f"unknown FMU name(s): {', '.join(unknown)}; known: {', '.join(FMU_MODULES)}")
    compiled, note = compiled_files(progress)
    progress(note)
    if compiled and os.access(PACKAGE_DIR, os.W_OK):
        install(compiled, PACKAGE_DIR)  # the in-process library runs compiled too
    tag = "" if target.version == 2 else f" ({target.label})"
    paths = []
    for name in names:
        path = out_dir / f"{name}.fmu"
        if force or is_stale(path, name, compiled, fmi=target.version):
            build_one(name, out_dir, compiled, fmi=target.version)
            progress(f"built {path}{tag}")
        else:
            progress(f"up to date {path}{tag}")
        paths.append(path)
    return paths


def describe(path, problems: int | None = None) -> str:
    """One line about a built FMU for ``vga-fmu build -v``: size, SHA-256 (first 12 hex digits), FMI
    version, the per-step code it runs on this interpreter and, if given, its validation problems."""
    import zipfile

    from ..compiled import fmu_status

    path = Path(path)
    data = path.read_bytes()
    with zipfile.ZipFile(path) as z:
        head = z.read("modelDescription.xml")[:400].decode("utf-8", "replace")
    m = re.search(r'fmiVersion="([^"]+)"', head)
    line = (f"  {path.name}: {len(data) / 1e6:.2f} MB, sha256 {hashlib.sha256(data).hexdigest()[:12]}, "
            f"FMI {m.group(1) if m else '?'}, per-step code: {fmu_status(path)}")
    return line + ("" if problems is None else f", {problems} validation problem(s)")


def validate_built(paths, verbose: bool = False, what: str = "FMU(s)") -> int:
    """Validate each built FMU with fmpy (its problems on stderr; ``verbose``: its :func:`describe` line)
    and print the count; 1 if any has a problem, else 0."""
    from fmpy.validation import validate_fmu

    bad = 0
    for p in paths:
        problems = validate_fmu(str(p))
        for pr in problems:
            print(f"{Path(p).name}: {pr}", file=sys.stderr)
        bad += len(problems)
        if verbose:
            print(describe(p, len(problems)))
    print(f"validated {len(paths)} {what}: {bad} problem(s)")
    return 1 if bad else 0
