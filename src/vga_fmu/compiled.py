"""Which per-step code runs: the compiled modules or their pure-Python sources.

The per-step modules (:data:`MODULES`) are plain Python; ``<module>.pxd``
beside each adds C types, and the build compiles the unchanged ``.py`` with
Cython in pure-Python mode (:mod:`vga_fmu.fmi.cython_build`; docs/model.md,
"Compiled per-step code"). The compiled extension modules sit next to the
sources, in the package folder (``vga-fmu build`` puts them there) and in each
FMU's bundle, together with ``_compiled.json``: the hash of the ``.py`` and
``.pxd`` each was compiled from, and the Python ABIs it was built for (one
extension file per module and CPython version: each interpreter picks its own).

At import (``vga_fmu/__init__.py`` calls :func:`activate`) the compiled modules
are used only when they belong to the sources beside them (same hashes) and
load in this interpreter; otherwise the package imports its ``.py`` sources:
another Python version or platform (the extension file is not even seen), a
source edited after the build, a failed load, or the environment variable
``VGA_FMU_PURE_PYTHON=1``. Both paths give the same results (tested bit for
bit). :func:`status` tells which path runs and why.

Compiled modules import the types of their siblings by their build-time names
(``vga_fmu.drive``, ...). Under the private name an FMU gives its bundle
(:mod:`vga_fmu.fmi.build`), :func:`activate` imports them in dependency order
with those names pointed at the bundle's own modules for the moment of the
import (the host's own ``vga_fmu`` entries are put back).

Standard library only (bundled in FMUs; never compiled itself).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
import json
import os
import sys

#: the compiled modules, in dependency order (each cimports only earlier ones); a dotted name is a module
#: of a subpackage (``vehicle.full_car``: ``vehicle/full_car.py``, its extension module beside it)
MODULES = ("linear", "kinematics", "control", "drive", "coupling", "converter", "actuator",
           "vehicle.full_car", "vehicle.suspension")
#: :data:`MODULES` with each subpackage just before its first module: the order of their import
IMPORT_ORDER = tuple(dict.fromkeys(n for m in MODULES for n in (m.rpartition(".")[0], m) if n))
#: the manifest the build writes beside the extension modules
MANIFEST = "_compiled.json"
#: the manifest key that says the modules were compiled with their ``.pxd`` C types (a module compiled
#: from its ``.py`` alone runs as untyped Python objects, ~20x slower than typed: never reported "compiled")
TYPED = "typed"
#: set to 1 to run the pure-Python sources whatever is compiled
ENV_PURE = "VGA_FMU_PURE_PYTHON"
#: the name the modules were compiled under
BUILD_PACKAGE = "vga_fmu"

_STATUS: dict[str, dict] = {}  # package name -> status


def module_path(folder: str, module: str) -> str:
    """The path of ``module`` (dotted within the package) in the package folder ``folder``, without its
    suffix: ``vehicle.full_car`` -> ``<folder>/vehicle/full_car``."""
    return os.path.join(folder, *module.split("."))


def source_hash(folder: str, module: str) -> str:
    """Hash of ``<module>.py`` and ``<module>.pxd`` in ``folder`` (what a compiled module is built from)."""
    h = hashlib.sha1()
    for ext in (".py", ".pxd"):
        path = module_path(folder, module) + ext
        h.update(ext.encode() + b"\0")
        if os.path.isfile(path):
            with open(path, "rb") as f:
                h.update(f.read())
    return h.hexdigest()


def abis(info: dict) -> dict:
    """ABI suffix -> Cython version of the extension modules a manifest ``info`` lists: ``abis`` (a build
    for several CPython versions), else its one ``abi``."""
    return dict(info.get("abis") or {info.get("abi"): info.get("cython")})


def abi_tag() -> str:
    """The extension-module suffix of this interpreter, e.g. ``.cpython-311-x86_64-linux-gnu.so``."""
    return importlib.machinery.EXTENSION_SUFFIXES[0]


def _extension(folder: str, module: str) -> str | None:
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = module_path(folder, module) + suffix
        if os.path.isfile(path):
            return path
    return None


class _SourceFinder:
    """A meta-path finder that imports the :data:`MODULES` of the registered packages from
    their ``.py``; one per process, shared by every copy of this module (each FMU's bundle
    has its own)."""

    vga_fmu_source_finder = True

    def __init__(self):
        self.packages: dict[str, str] = {}  # package name -> folder

    def find_spec(self, fullname, path=None, target=None):
        for pkg, folder in self.packages.items():
            if fullname.startswith(pkg + "."):
                module = fullname[len(pkg) + 1:]
                if module in MODULES:
                    return importlib.util.spec_from_file_location(fullname, module_path(folder, module) + ".py")
        return None


def _source_finder() -> _SourceFinder:
    for f in sys.meta_path:
        if getattr(f, "vga_fmu_source_finder", False):
            return f
    f = _SourceFinder()
    sys.meta_path.insert(0, f)
    return f


def _why_not(folder: str) -> str | None:
    """Why the compiled modules in ``folder`` are not to be used, or None."""
    if os.environ.get(ENV_PURE, "") not in ("", "0"):
        return f"{ENV_PURE} is set"
    manifest = os.path.join(folder, MANIFEST)
    if not os.path.isfile(manifest):
        return "not compiled (no C compiler or Cython at build time, or not built)"
    try:
        with open(manifest) as f:
            info = json.load(f)
    except (OSError, ValueError) as e:
        return f"unreadable {MANIFEST}: {e}"
    if abi_tag() not in abis(info):
        return f"compiled for {', '.join(abis(info))}, this interpreter loads {abi_tag()}"
    if info.get(TYPED) is not True:
        return "compiled without the .pxd C types (an untyped build, ~20x slower): rebuild (vga-fmu build --force)"
    for m in MODULES:
        if _extension(folder, m) is None:
            return f"no extension module for {m}"
        if info.get("sources", {}).get(m) != source_hash(folder, m):
            return f"{m}.py or {m}.pxd changed after the build"
    return None


def activate(package: str, folder: str) -> dict:
    """Choose the path for the package ``package`` in ``folder`` (called by its ``__init__``).

    Returns the status (see :func:`status`).
    """
    reason = _why_not(folder)
    if reason is None:
        try:
            _import_compiled(package)
        except ImportError as e:  # e.g. a libc too old for the extension
            for m in MODULES:
                sys.modules.pop(f"{package}.{m}", None)
            reason = f"the compiled modules do not load here: {e}"
    if reason is not None:
        _source_finder().packages[package] = folder
    st = {"path": "python" if reason else "compiled", "reason": reason or f"Cython, {abi_tag()}",
          "modules": list(MODULES)}
    _STATUS[package] = st
    return st


def _import_compiled(package: str) -> None:
    """Import the compiled modules of ``package`` now, in dependency order (see the module docstring)."""
    if package == BUILD_PACKAGE:
        return  # imported as usual, under the names they were compiled with
    names = [BUILD_PACKAGE] + [f"{BUILD_PACKAGE}.{m}" for m in IMPORT_ORDER]
    saved = {n: sys.modules[n] for n in names if n in sys.modules}
    try:
        sys.modules[BUILD_PACKAGE] = sys.modules[package]
        for m in IMPORT_ORDER:
            sys.modules[f"{BUILD_PACKAGE}.{m}"] = importlib.import_module(f"{package}.{m}")
    finally:
        for n in names:
            sys.modules.pop(n, None)
        sys.modules.update(saved)


def relocate(package: str, folder: str) -> None:
    """Import the sources of ``package`` from ``folder`` from now on (an FMU of the same build,
    extracted elsewhere, takes over a private package whose first folder may be gone)."""
    for f in sys.meta_path:
        if getattr(f, "vga_fmu_source_finder", False) and package in f.packages:
            f.packages[package] = folder


def status(package: str = "vga_fmu") -> dict:
    """``{"path": "compiled" | "python", "reason": ..., "modules": [...]}`` for ``package``
    (the package name an FMU's bundle runs under, or ``vga_fmu``)."""
    return dict(_STATUS.get(package, {"path": "python", "reason": "package not initialised",
                                      "modules": list(MODULES)}))


def fmu_status(path) -> str:
    """What per-step code the FMU at ``path`` runs on this interpreter (from its bundled manifest)."""
    import zipfile

    with zipfile.ZipFile(path) as z:
        try:
            info = json.loads(z.read(f"resources/vga_fmu/{MANIFEST}"))
        except KeyError:
            return "pure Python (the FMU was built without compiled modules)"
    if os.environ.get(ENV_PURE, "") not in ("", "0"):
        return f"pure Python here ({ENV_PURE} is set; compiled for {info.get('abi')})"
    if info.get(TYPED) is not True:
        return "pure Python (the bundled modules were compiled without their .pxd C types: rebuild the FMU)"
    if abi_tag() not in abis(info):
        return (f"pure Python here (compiled for {', '.join(abis(info))}; this interpreter loads {abi_tag()}: "
                "the bundled sources run)")
    return f"compiled (Cython {abis(info)[abi_tag()]}, {abi_tag()})"
