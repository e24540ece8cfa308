"""Standalone FMUs: the ordinary FMU plus its own Python runtime and a small C loader.

``vga-fmu build --standalone [NAME ...] [-o DIR]`` writes ``DIR/standalone/<Name>.fmu``
(FMI 2.0, Linux x86_64; with ``--fmi 3`` FMI 3.0 into ``DIR/fmi3/standalone/``). Such an FMU loads in a host that has no Python at all
(docs/vehicle-integration.md, "Standalone FMUs"). It is the ordinary build
(:func:`vga_fmu.fmi.build.build_one`: the same model description, bundle and
compiled per-step modules) with three changes:

- ``binaries/linux64/<Name>.so`` is the loader compiled from ``standalone_loader.c``
  (no equation in it). At ``fmi2Instantiate`` it uses the interpreter already in
  the process (a Python host, a tool that embeds Python, an earlier standalone FMU)
  or else starts the FMU's own, isolated from the host's environment, and forwards
  every call to pythonfmu's wrapper;
- pythonfmu's wrapper (the ordinary ``binaries/linux64/<Name>.so``) moves to
  ``resources/python-runtime/lib/pythonfmu-export.so``, beside the build
  interpreter's ``libpython3.X.so.1.0`` (stripped) and the part of its standard
  library the FMUs import (:func:`traced_stdlib`: pure modules as source plus
  unchecked-hash ``.pyc``, extension modules from ``lib-dynload`` stripped);
- ``binaries/win64`` is left out (a win64 standalone FMU is not built; the
  documentation says what it needs), and the ``guid`` is recomputed from the new content.

Reproducible: members sorted, times from ``SOURCE_DATE_EPOCH`` or 1980-01-01, fixed
modes, bytecode compiled in one fresh child process in a fixed order. Standard library only
(plus the C compiler and ``strip`` at build time).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

#: standalone builds go to this subfolder of the output folder (fmus/standalone/)
SUBDIR = "standalone"
#: the runtime folder inside resources/ (a name Python cannot import: resources/ is on sys.path)
RUNTIME = "python-runtime"
WRAPPER = "pythonfmu-export.so"
LOADER_SOURCE = Path(__file__).with_name("standalone_loader.c")
#: the most a standalone FMU may weigh
MAX_BYTES = 25 * 1024 * 1024
#: modules an FMU may import only on a rare path (an error's traceback, state serialisation): always carried
EXTRA_MODULES = ("traceback", "linecache", "tokenize", "json", "pickle", "copy", "struct", "warnings",
                 "weakref", "encodings.latin_1", "encodings.ascii", "encodings.utf_8", "encodings.aliases")

#: run in a child ``python -I -S``: import what pythonfmu's wrapper imports for each FMU and drive it as
#: the wrapper does (instantiate, set up, initialise, step, get/set/serialise state, a bad input,
#: terminate); print the standard-library files the process then holds (JSON).
_TRACE = r"""
import json, os, sys, sysconfig, zipfile, tempfile, xml.etree.ElementTree as ET
stdlib = os.path.realpath(sysconfig.get_paths()["stdlib"])
for fmu in sys.argv[1:]:
    res = tempfile.mkdtemp(prefix="vgafmu_trace_")
    with zipfile.ZipFile(fmu) as z:
        z.extractall(res)
        md = ET.fromstring(z.read("modelDescription.xml"))
    if md.get("fmiVersion", "").startswith("3"):  # pythonfmu3: what importing its script imports
        resources = os.path.join(res, "resources")
        sys.path.insert(0, resources)
        name = open(os.path.join(resources, "slavemodule.txt")).read().split()[0]
        __import__(name)
        continue
    reals = {v.get("name"): (int(v.get("valueReference")), v.get("causality")) for v in md.iter("ScalarVariable")
             if v.find("Real") is not None}
    resources = os.path.join(res, "resources")
    sys.path.insert(0, resources)
    name = open(os.path.join(resources, "slavemodule.txt")).read().split()[0]
    module = __import__(name)
    exec(compile(open(os.path.join(resources, name + ".py")).read(), name, "exec"), module.__dict__, {})
    from pythonfmu import Fmi2Slave
    cls = next(c for c in vars(module).values() if isinstance(c, type) and issubclass(c, Fmi2Slave) and c is not Fmi2Slave)
    for attempt in range(2):
        inst = cls(instance_name="trace", resources=resources, logger=0, visible=0)
        inst._get_log_queue()
        inst.setup_experiment(0.0, None, None)
        inst.enter_initialization_mode()
        inst.exit_initialization_mode()
        ins = [vr for vr, c in reals.values() if c == "input"]
        inst.set_real(ins, [0.0] * len(ins))
        for k in range(3):
            inst.do_step(k * 1e-3, 1e-3)
            inst.get_real([vr for vr, _ in reals.values()])
        state = inst._get_fmu_state()
        inst._set_fmu_state(cls._fmu_state_from_bytes(cls._fmu_state_to_bytes(state)))
        inst.set_real(ins, [float("nan")] * len(ins))
        try:
            inst.do_step(3e-3, 1e-3)
        except Exception:
            pass
        inst.terminate()
files = set()
for m in list(sys.modules.values()):
    f = getattr(m, "__file__", None)
    if f and os.path.realpath(f).startswith(stdlib + os.sep):
        files.add(os.path.relpath(os.path.realpath(f), stdlib))
print(json.dumps(sorted(files)))
"""


class StandaloneError(RuntimeError):
    """A standalone build that cannot be made here: the message says what is missing."""


def default_out(out: str | Path) -> Path:
    return Path(out) / SUBDIR


def _py_version() -> str:
    return f"{sys.version_info.major}.{sys.version_info.minor}"


def libpython() -> Path:
    """The build interpreter's shared libpython (``libpython3.X.so.1.0``)."""
    name = sysconfig.get_config_var("INSTSONAME") or f"libpython{_py_version()}.so.1.0"
    for d in (sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LIBPL"), sys.base_prefix + "/lib"):
        if d and (Path(d) / name).is_file():
            return Path(d) / name
    raise StandaloneError(f"no shared {name} for {sys.executable} (Python {_py_version()}): a standalone "
                          "FMU carries the build interpreter's libpython; build with a Python configured "
                          "with --enable-shared (pyenv: PYTHON_CONFIGURE_OPTS=--enable-shared)")


def traced_stdlib(fmus) -> list[str]:
    """Standard-library files (relative to the stdlib folder) that the ordinary ``fmus`` import when driven
    as pythonfmu's wrapper drives them (compiled and pure-Python per-step path), with the ``__init__.py``
    of their packages and :data:`EXTRA_MODULES`."""
    code = _TRACE.replace("files = set()", "import importlib\nfor m in %r:\n    importlib.import_module(m)\n"
                          "files = set()" % (EXTRA_MODULES,))
    files: set[str] = set()
    # the child extracts each FMU into its temporary folder (TMPDIR): this one, removed when it has ended
    with tempfile.TemporaryDirectory(prefix="vgafmu_trace_") as scratch:
        for pure in ("0", "1"):  # the compiled and the pure-Python per-step path (VGA_FMU_PURE_PYTHON in the host)
            r = subprocess.run([sys.executable, "-I", "-S", "-c", code, *map(str, fmus)], capture_output=True,
                               text=True, env={**os.environ, "VGA_FMU_EXIT_GUARD": "0", "VGA_FMU_PURE_PYTHON": pure,
                                               "TMPDIR": scratch})
            if r.returncode != 0:
                raise StandaloneError(f"tracing the standard-library imports of {', '.join(map(str, fmus))} "
                                      f"failed:\n{r.stderr[-3000:]}")
            files |= set(json.loads(r.stdout.strip().splitlines()[-1]))
    for f in list(files):  # every package on the way
        parts = Path(f).parts[:-1]
        for k in range(1, len(parts) + 1):
            init = Path(*parts[:k], "__init__.py")
            if init.parts[0] != "lib-dynload" and (Path(sysconfig.get_paths()["stdlib"]) / init).is_file():
                files.add(str(init))
    return sorted(files)


def _strip(path: Path) -> None:
    strip = shutil.which("strip")
    if strip:
        subprocess.run([strip, "--strip-unneeded", str(path)], check=True, capture_output=True)


def compile_loader(dest: Path, fmi: str = "2") -> Path:
    """Compile :data:`LOADER_SOURCE` for the build interpreter's version and FMI ``fmi`` into ``dest``."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise StandaloneError("no C compiler (cc) to build the standalone FMU's loader")
    soname = Path(libpython()).name
    cmd = [*cc.split(), "-O2", "-g0", "-shared", "-fPIC", "-fvisibility=hidden", "-Wall",
           "-Wno-format-truncation", "-I" + sysconfig.get_paths()["include"],
           f'-DVGA_PY_VERSION="{_py_version()}"', f'-DVGA_LIBPYTHON="{soname}"',
           *(["-DVGA_FMI3"] if fmi == "3" else []), "-Wl,-z,nodelete", "-Wl,--build-id=none", "-s",
           "-o", str(dest), str(LOADER_SOURCE), "-ldl", "-lpthread"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise StandaloneError(f"compiling {LOADER_SOURCE.name} failed:\n{' '.join(cmd)}\n{r.stderr[-3000:]}")
    return dest


def runtime_files(fmus, work: Path) -> dict[str, bytes]:
    """The runtime's members (``resources/python-runtime/...`` -> bytes) for the ordinary ``fmus``."""
    ver = _py_version()
    stdlib = Path(sysconfig.get_paths()["stdlib"])
    base = f"resources/{RUNTIME}/lib"
    out: dict[str, bytes] = {}
    lib = work / Path(libpython()).name
    shutil.copyfile(libpython(), lib)
    _strip(lib)
    out[f"{base}/{lib.name}"] = lib.read_bytes()
    files = traced_stdlib(fmus)
    pure = [f for f in files if f.endswith(".py")]
    for f in files:
        if not f.endswith(".py"):  # an extension module (lib-dynload)
            dst = work / Path(f).name
            shutil.copyfile(stdlib / f, dst)
            _strip(dst)
            out[f"{base}/python{ver}/{f}"] = dst.read_bytes()
    # bytecode: one fresh child, fixed order, unchecked hash (no mtime in the file), file names relative
    pyc_dir = work / "pyc"
    code = ("import py_compile, sys\nsrc, dst = sys.argv[1], sys.argv[2]\nfor f in sys.argv[3:]:\n"
            "    py_compile.compile(src + '/' + f, cfile=dst + '/' + f + 'c', dfile=f, doraise=True,\n"
            "        invalidation_mode=py_compile.PycInvalidationMode.UNCHECKED_HASH)\n")
    subprocess.run([sys.executable, "-I", "-S", "-c", code, str(stdlib), str(pyc_dir), *pure], check=True,
                   env={**os.environ, "PYTHONHASHSEED": "0"})
    tag = sys.implementation.cache_tag
    for f in pure:
        p = Path(f)
        out[f"{base}/python{ver}/{f}"] = (stdlib / f).read_bytes()
        pyc = p.parent / "__pycache__" / f"{p.stem}.{tag}.pyc"
        out[f"{base}/python{ver}/{pyc.as_posix()}"] = (pyc_dir / (f + "c")).read_bytes()
    return out


def _guid(files: dict[str, bytes], md: bytes) -> bytes:
    """``md`` with its guid (FMI 3.0: instantiationToken) recomputed from the other members (as the
    ordinary build derives it)."""
    from .modeldesc import content_token

    digest = hashlib.sha256()
    for name in sorted(files):
        if name not in ("modelDescription.xml", "documentation/index.html"):
            digest.update(name.encode() + b"\0" + hashlib.sha256(files[name]).digest())
    root = ET.fromstring(md)
    if root.get("fmiVersion", "").startswith("3"):
        root.set("instantiationToken", "{" + content_token(root, "instantiationToken", digest.digest()) + "}")
    else:
        root.set("guid", content_token(root, "guid", digest.digest()))
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def make_standalone(ordinary: Path, target: Path, loader: Path, runtime: dict[str, bytes], slave_cls) -> Path:
    """Write the standalone FMU ``target`` from the ordinary FMU ``ordinary`` (atomically)."""
    from .fmudoc import DOC_PATH, render
    from .modeldesc import zip_entry, source_date_epoch

    with zipfile.ZipFile(ordinary) as z:
        files = {i.filename: z.read(i) for i in z.infolist() if not i.is_dir()}
    root = ET.fromstring(files["modelDescription.xml"])
    ident = root.find("CoSimulation").get("modelIdentifier")
    platform = "x86_64-linux" if root.get("fmiVersion", "").startswith("3") else "linux64"
    wrapper = files.pop(f"binaries/{platform}/{ident}.so")
    for name in [n for n in files if n.startswith("binaries/") and not n.startswith(f"binaries/{platform}/")]:
        del files[name]  # win64: not standalone there (docs/vehicle-integration.md)
    files[f"binaries/{platform}/{ident}.so"] = loader.read_bytes()
    files[f"resources/{RUNTIME}/lib/{WRAPPER}"] = wrapper
    files.update(runtime)
    files["modelDescription.xml"] = _guid(files, files["modelDescription.xml"])
    if DOC_PATH in files:
        files[DOC_PATH] = render(files["modelDescription.xml"], slave_cls).encode()
    epoch = source_date_epoch()
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w") as zout:
            for name in sorted(files):
                zout.writestr(zip_entry(name, epoch), files[name], compresslevel=6)
        size = os.path.getsize(tmp)
        if size > MAX_BYTES:
            raise StandaloneError(f"{target.name}: {size} bytes, more than the {MAX_BYTES} a standalone FMU may weigh")
        from ..files import file_mode

        os.chmod(tmp, file_mode())
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return target


def build_all(out_dir, names=None, force: bool = False, progress=print, ordinary_dir=None,
              fmi: str = "2") -> list[Path]:
    """Build the named FMUs (default all) as standalone FMUs (FMI ``fmi``) into ``out_dir``, where missing or
    made from other inputs than now (:func:`build_key`, recorded in the FMU); ``force``: rebuild all.

    ``ordinary_dir``: where the ordinary builds they are made from are (built there if missing or stale;
    default ``out_dir``'s parent: ``fmus/standalone`` from ``fmus``, ``fmus/fmi3/standalone`` from
    ``fmus/fmi3``). The runtime is traced over every FMU of the project (for FMI 3.0 the FMI 2.0 builds
    are driven, in ``fmus``, and the FMI 3.0 scripts imported), so that standalone FMUs of one build agree
    on it in one process."""
    from . import build as _build

    if not sys.platform.startswith("linux"):
        raise StandaloneError("standalone FMUs are built on Linux x86_64 only (docs/vehicle-integration.md)")
    out_dir = Path(out_dir)
    ordinary_dir = Path(ordinary_dir) if ordinary_dir is not None else out_dir.parent
    names = list(names) if names else list(_build.FMU_MODULES)
    unknown = [n for n in names if n not in _build.FMU_MODULES]
    if unknown:
        raise ValueError(f"unknown FMU name(s): {', '.join(unknown)}; known: {', '.join(_build.FMU_MODULES)}")
    quiet = lambda *_: None  # noqa: E731
    if fmi == "3":
        ordinary = dict(zip(_build.FMU_MODULES, _build.build_all(ordinary_dir, None, force=force, progress=quiet,
                                                                 fmi=3)))
        traced = _build.build_all(ordinary_dir.parent, None, force=force, progress=quiet) + list(ordinary.values())
    else:
        ordinary = dict(zip(_build.FMU_MODULES, _build.build_all(ordinary_dir, None, force=force, progress=quiet)))
        traced = list(ordinary.values())
    key = build_key(traced, fmi)
    todo = [n for n in names if force or stored_key(out_dir / f"{n}.fmu") != key]
    for name in names:
        if name not in todo:
            progress(f"up to date {out_dir / f'{name}.fmu'} (standalone, FMI {fmi}.0)")
    if not todo:
        return [out_dir / f"{n}.fmu" for n in names]
    with tempfile.TemporaryDirectory(prefix="vgafmu_standalone_") as tmp:
        tmp = Path(tmp)
        runtime = runtime_files(traced, tmp)
        runtime[KEY_MEMBER] = key.encode()
        loader = compile_loader(tmp / "loader.so", fmi)
        for name in todo:
            target = make_standalone(ordinary[name], out_dir / f"{name}.fmu", loader, runtime,
                                     _build.slave_class(name))
            progress(f"built {target} ({target.stat().st_size / 1e6:.1f} MB, standalone, FMI {fmi}.0)")
    return [out_dir / f"{n}.fmu" for n in names]


#: the member that records what a standalone FMU was made from (:func:`build_key`)
KEY_MEMBER = f"resources/{RUNTIME}/build-key.txt"


def build_key(ordinary_fmus, fmi: str) -> str:
    """What a standalone build is made from: the ordinary FMUs (their bytes: reproducible builds), the
    loader's source, this module, the interpreter (version, libpython, standard-library folder)."""
    h = hashlib.sha256(f"{fmi}|{sys.version}|{sysconfig.get_paths()['stdlib']}".encode())
    lib = libpython()
    st = lib.stat()
    h.update(f"{lib}|{st.st_size}|{st.st_mtime_ns}".encode())
    for f in [*sorted(map(Path, ordinary_fmus)), LOADER_SOURCE, Path(__file__)]:
        h.update(f.name.encode() + b"\0" + hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def stored_key(fmu: Path) -> str | None:
    """The build key recorded in the standalone FMU ``fmu``, or None (missing, unreadable, none)."""
    try:
        with zipfile.ZipFile(fmu) as z:
            return z.read(KEY_MEMBER).decode()
    except (OSError, KeyError, zipfile.BadZipFile, UnicodeDecodeError):
        return None


def no_python_command(argv: list[str]) -> list[str]:
    """``argv`` run with ``env -i`` in a mount namespace where every Python install, libpython and venv
    of this machine is hidden (empty tmpfs over folders, /dev/null over files): a stand-in for a host
    machine without Python (needs root and util-linux ``unshare``). The command fails with exit 97 if a
    ``python3`` still runs in there."""
    import glob

    dirs = {"/root/.pyenv", sys.base_prefix, sys.prefix, str(Path(sys.executable).parent)}
    dirs |= set(glob.glob("/usr/lib/python3*")) | set(glob.glob("/usr/local/lib/python3*"))
    dirs |= {str(Path(p).parent) for p in glob.glob("/work/**/pyvenv.cfg", recursive=True)
             if p.count("/") <= 6}
    files = set(glob.glob("/usr/lib/*/libpython*")) | set(glob.glob("/usr/lib/libpython*")) \
        | set(glob.glob("/usr/bin/python*")) | set(glob.glob("/usr/local/bin/python*"))
    dirs = sorted(os.path.realpath(d) for d in dirs if os.path.isdir(d))
    dirs = [d for k, d in enumerate(dirs) if d not in ("/", "/usr", "/usr/local")
            and not any(d.startswith(e + "/") or d == e for e in dirs[:k])]  # once, outermost first
    script = "set -e\n" + "".join(f"mount -t tmpfs none '{d}'\n" for d in dirs) \
        + "".join(f"mount --bind /dev/null '{f}'\n" for f in sorted({os.path.realpath(f) for f in files})
                  if os.path.isfile(f) and not any(f.startswith(d + "/") for d in dirs)) \
        + "for p in python3 python3.11 python; do ! command -v $p >/dev/null 2>&1 || ! $p -c 1 2>/dev/null " \
          "|| { echo \"a Python is still visible: $p\" >&2; exit 97; }; done\n" \
        + 'exec env -i "$@"\n'
    return ["unshare", "-m", "sh", "-c", script, "sh", *argv]
