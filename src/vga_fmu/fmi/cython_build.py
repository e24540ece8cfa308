"""Compile the per-step modules with Cython, from the unchanged ``.py`` and their ``.pxd``.

:func:`compile_modules` compiles :data:`vga_fmu.compiled.MODULES` in pure-Python
mode (the ``.py`` is the implementation, ``<module>.pxd`` beside it declares the
C types) for the running interpreter, caches the result by the sources' hash,
and copies the extension modules with their manifest (``_compiled.json``) into a
package folder: the development package (so that the in-process library runs
compiled) and each FMU's bundle. Without Cython or a working C compiler, or with
``VGA_FMU_PURE_PYTHON=1``, or when a ``.pxd`` is missing (an install that
left them out: compiled without its types a module is ~20x slower), it compiles nothing and says why: the package and
the FMUs then run their pure-Python sources, which give the same results
(docs/model.md, "Compiled per-step code").

The compiler runs in a child process (its output is kept for the message if it
fails) with ``-O2 -ffp-contract=off``: no fused multiply-add, so that the C
arithmetic rounds exactly as CPython's and both paths agree bit for bit.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ..compiled import ENV_PURE, MANIFEST, MODULES, TYPED, abi_tag, module_path, source_hash

PACKAGE_DIR = Path(__file__).resolve().parent.parent  # .../vga_fmu

#: what the child process runs: cythonize + setuptools build_ext, in place in its folder
_COMPILE = r"""
import os, sys
from setuptools import Distribution, Extension
from Cython.Build import cythonize
root, modules = sys.argv[1], sys.argv[2].split(",")
os.chdir(root)
exts = [Extension(f"vga_fmu.{m}", ["vga_fmu/" + m.replace(".", "/") + ".py"], extra_compile_args=["-O2", "-g0", "-ffp-contract=off"], extra_link_args=["-s"])
        for m in modules]
exts = cythonize(exts, compiler_directives={"language_level": 3}, quiet=True)
dist = Distribution({"ext_modules": exts, "script_name": "build", "script_args": []})
cmd = dist.get_command_obj("build_ext")
cmd.inplace = True
cmd.build_temp = os.path.join(root, "tmp")
cmd.ensure_finalized()
cmd.run()
"""


def cython_version() -> str | None:
    try:
        import Cython
    except ImportError:
        return None
    return Cython.__version__


def cache_key() -> str:
    """Hash of the sources, the interpreter's ABI, the Cython version and the compile settings."""
    return _key(abi_tag(), cython_version(), sys.version)


def cache_root() -> Path:
    """``build/cython`` beside ``src/`` for a source checkout, else a user cache folder."""
    checkout = PACKAGE_DIR.parent.parent
    if (checkout / "pyproject.toml").is_file() and os.access(checkout, os.W_OK):
        return checkout / "build" / "cython"
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vga-fmu" / "cython"


def _cause(output: str) -> str:
    """The likely cause of a failed compile, from the compiler process's output."""
    import re

    m = re.search(r"No module named '([^']+)'", output)
    if m:
        return f"the Python module {m.group(1)} is missing: pip install {m.group(1).split('.')[0]}"
    if re.search(r"command '[^']*' failed|No such file or directory: '[^']*(cc|gcc|clang)'|unable to execute|"
                 r"compiler", output, re.I):
        return "no working C compiler"
    return "see the compiler's last lines"


#: the CPython versions an FMU carries compiled modules for, where the build machine can compile for them
PYTHON_VERSIONS = ("3.10", "3.11", "3.12", "3.13")
#: interpreters (os.pathsep-separated) to compile for besides the running one; default: the build venvs
#: that :func:`prepare` made (an empty value: the running interpreter only)
ENV_PYTHONS = "VGA_FMU_PYTHONS"

#: what an interpreter tells about itself: its extension suffix, version, Cython version (or none)
_PROBE = r"""
import importlib.machinery, importlib.util, json, sys
try:
    import Cython
    cy = Cython.__version__
except ImportError:
    cy = None
print(json.dumps({"abi": importlib.machinery.EXTENSION_SUFFIXES[0], "version": sys.version, "cython": cy,
                  "setuptools": importlib.util.find_spec("setuptools") is not None,
                  "short": "%d.%d" % sys.version_info[:2]}))
"""


def _venv_root() -> Path:
    """Where :func:`prepare` puts one build venv per Python version (``<root>/3.X``)."""
    return cache_root().parent / "cython-pythons"


def base_interpreters() -> dict[str, str]:
    """Version ``3.X`` -> a CPython of that version on this machine (pyenv's versions, ``python3.X`` on PATH)."""
    found = {}
    pyenv = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"
    for v in PYTHON_VERSIONS:
        cands = sorted(pyenv.glob(f"{v}.*/bin/python{v}"), reverse=True) if pyenv.is_dir() else []
        exe = shutil.which(f"python{v}")
        for c in [str(c) for c in cands] + ([exe] if exe else []):
            if os.access(c, os.X_OK):
                found[v] = c
                break
    return found


def prepare(versions=None, progress=print) -> dict[str, str]:
    """Make a build venv with Cython and setuptools for each CPython 3.10-3.13 of the machine other than
    the running one (``python -m vga_fmu.fmi.cython_build --prepare``; .ci/run does it). Returns version ->
    what happened."""
    here = "%d.%d" % sys.version_info[:2]
    done = {}
    for v, base in base_interpreters().items():
        if v == here or (versions and v not in versions):
            continue
        venv = _venv_root() / v
        py = venv / "bin" / "python"
        try:
            if not py.is_file():
                subprocess.run([base, "-m", "venv", str(venv)], check=True, capture_output=True, timeout=300)
            subprocess.run([str(py), "-m", "pip", "install", "-q", "cython>=3.0", "setuptools>=61"], check=True,
                           capture_output=True, text=True, timeout=900)
            done[v] = f"ready: {py}"
        except (OSError, subprocess.SubprocessError) as e:
            done[v] = f"failed: {getattr(e, 'stderr', None) or e}".strip()[-400:]
        progress(f"Cython build venv for Python {v}: {done[v]}")
    return done


def _other_pythons() -> list[str]:
    env = os.environ.get(ENV_PYTHONS)
    if env is not None:
        return [p for p in env.split(os.pathsep) if p]
    root = _venv_root()
    return [str(root / v / "bin" / "python") for v in PYTHON_VERSIONS if (root / v / "bin" / "python").is_file()]


_probed: dict = {}  # interpreter -> what it told (once per process: a build_all per run asks again)


def _probe(python: str) -> dict | None:
    if python not in _probed:
        _probed[python] = _ask(python)
    return _probed[python]


def _ask(python: str) -> dict | None:
    try:
        out = subprocess.run([python, "-c", _PROBE], capture_output=True, text=True, timeout=60)
        return json.loads(out.stdout.strip().splitlines()[-1]) if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError, ValueError, IndexError):
        return None


def _short(abi: str) -> str:
    """``.cpython-311-x86_64-linux-gnu.so`` -> ``CPython 3.11``."""
    tag = abi.strip(".").split("-")
    return f"CPython {tag[1][0]}.{tag[1][1:]}" if len(tag) > 1 and tag[0] == "cpython" and tag[1].isdigit() else abi


def _key(abi: str, cython: str | None, version: str) -> str:
    h = hashlib.sha1(f"{abi}|{cython}|{version}|{_COMPILE}|{TYPED}".encode())
    for m in MODULES:
        h.update(source_hash(str(PACKAGE_DIR), m).encode())
    return h.hexdigest()[:16]


def _compile_one(python: str, abi: str, cython: str, key: str, progress) -> tuple[Path | None, str]:
    """The cache folder of the modules compiled by interpreter ``python`` (ABI ``abi``), compiling them
    if not cached; ``(None, why not)`` if the compile failed."""
    cache = cache_root() / key
    if (cache / MANIFEST).is_file():
        return cache, "cached"
    progress(f"compiling the per-step modules with Cython {cython} for {abi.strip('.')} ({', '.join(MODULES)}) ...")
    with tempfile.TemporaryDirectory(prefix="vgafmu_cython_") as tmp:
        pkg = Path(tmp) / "vga_fmu"
        pkg.mkdir()
        (pkg / "__init__.py").write_text("")
        for m in MODULES:
            rel = module_path("", m)
            (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
            (pkg / rel).with_name("__init__.py").touch()  # a subpackage: Cython names the module from these
            for ext in (".py", ".pxd"):
                shutil.copy2(PACKAGE_DIR / (rel + ext), pkg / (rel + ext))
        try:
            out = subprocess.run([python, "-c", _COMPILE, tmp, ",".join(MODULES)],
                                 capture_output=True, text=True, timeout=900)
        except (OSError, subprocess.TimeoutExpired) as e:
            return None, f"the compiler did not run: {e})"
        built = {m: pkg / (module_path("", m) + abi) for m in MODULES}
        if out.returncode != 0 or not all(f.is_file() for f in built.values()):
            text = (out.stderr or out.stdout).strip()
            tail = "\n    ".join(text.splitlines()[-6:])
            return None, f"compiling failed: {_cause(text)}):\n    {tail}"
        info = {"abi": abi, "cython": cython, TYPED: True,
                "sources": {m: source_hash(str(pkg), m) for m in MODULES}}
        _store(cache, {module_path("", m) + abi: f for m, f in built.items()}, info)
    return cache, "compiled"


def member(f: Path) -> str:
    """The path in the package of a file of a cache folder that :func:`compiled_files` returned (its extension
    modules sit where their sources are: ``vehicle/full_car.cpython-311-x86_64-linux-gnu.so``)."""
    return Path(*Path(f).relative_to(cache_root()).parts[1:]).as_posix()


def _files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file())


def _store(cache: Path, files: dict, info: dict) -> None:
    """Put ``files`` (path in the package -> file) and the manifest ``info`` into the cache folder ``cache``,
    whole or not at all."""
    cache.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".tmp-", dir=cache.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)  # mkdtemp's 0700 would ignore the umask
    for rel, f in files.items():
        (staging / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(f, staging / rel)
    (staging / MANIFEST).write_text(json.dumps(info, indent=1) + "\n")
    try:
        os.replace(staging, cache)  # whole or not at all (a concurrent build may win)
    except OSError:
        shutil.rmtree(staging, ignore_errors=True)


def compiled_files(progress=print) -> tuple[list[Path], str]:
    """The extension modules and manifest for the current sources (compiled if not cached).

    The modules are compiled for the running interpreter and for every other CPython that has a
    build venv (:func:`prepare`; or those in ``VGA_FMU_PYTHONS``): an FMU then carries one extension
    file per ABI, and the manifest lists them (``abis``); at import each interpreter picks its own
    (:mod:`vga_fmu.compiled`). Returns ``(files, note)``: ``files`` is empty when nothing could be
    compiled for the running interpreter, and ``note`` says what was done or why not.
    """
    if os.environ.get(ENV_PURE, "") not in ("", "0"):
        return [], f"per-step code: pure Python ({ENV_PURE} is set)"
    version = cython_version()
    if version is None:
        return [], "per-step code: pure Python (Cython is not installed: pip install cython)"
    missing = [module_path("", m) + ".pxd" for m in MODULES
               if not os.path.isfile(module_path(str(PACKAGE_DIR), m) + ".pxd")]
    if missing:  # compiled without them, the modules would be untyped Python objects: ~20x slower
        return [], (f"per-step code: pure Python (the C type declarations {', '.join(missing)} are missing "
                    f"from {PACKAGE_DIR}: an incomplete install; reinstall vga-fmu)")
    import importlib.util

    key = cache_key()
    if not (cache_root() / key / MANIFEST).is_file() and importlib.util.find_spec("setuptools") is None:
        return [], ("per-step code: pure Python (setuptools is not installed, and the Cython compile needs "
                    "it: pip install setuptools)")
    own, how = _compile_one(sys.executable, abi_tag(), version, key, progress)
    if own is None:
        return [], f"per-step code: pure Python ({how}"
    folders, others, skipped, cached = {abi_tag(): own}, {abi_tag(): version}, [], how == "cached"
    for python in _other_pythons():
        info = _probe(python)
        if info is None or not info["cython"] or not info["setuptools"]:
            skipped.append(f"{python}: {'does not run' if info is None else 'no Cython or setuptools'}")
            continue
        if info["abi"] in folders:
            continue
        folder, why = _compile_one(python, info["abi"], info["cython"],
                                   _key(info["abi"], info["cython"], info["version"]), progress)
        if folder is None:
            skipped.append(f"Python {info['short']} ({why}")
            continue
        folders[info["abi"]], others[info["abi"]] = folder, info["cython"]
        cached = cached and why == "cached"
    abis = ", ".join(_short(a) for a in folders)
    note = f"per-step code: compiled (Cython {version}, {abis}{', cached' if cached else ''})"
    if skipped:
        note += "; not for " + "; ".join(skipped)
    if len(folders) == 1:
        return _files(own), note
    combined = cache_root() / ("multi-" + hashlib.sha1("|".join(f.name for f in folders.values()).encode())
                                .hexdigest()[:16])
    if not (combined / MANIFEST).is_file():
        info = json.loads((own / MANIFEST).read_text())
        info["abis"] = others
        _store(combined, {f.relative_to(d).as_posix(): f for d in folders.values() for f in _files(d)
                          if f.name != MANIFEST}, info)
    return _files(combined), note


def install(files, dest: Path) -> None:
    """Copy the extension modules and manifest into the package folder ``dest`` (each replaces the
    file of its name; the manifest says which ABIs belong to the sources)."""
    dest = Path(dest)
    mine = [f for f in files if f.name == MANIFEST]
    if mine and (dest / MANIFEST).is_file() and (dest / MANIFEST).read_bytes() == mine[0].read_bytes() \
            and all((dest / member(f)).is_file() for f in files):
        return  # already there (a running process may have them loaded: leave them)
    for f in files:
        target = dest / member(f)
        tmp = target.with_name(f".{target.name}.tmp")
        shutil.copy2(f, tmp)
        os.replace(tmp, target)


if __name__ == "__main__":  # its command line: vga_fmu.cli.cython_build
    from vga_fmu.cli.cython_build import main

    sys.exit(main())
