"""What each kind of host needs to load these FMUs: ``vga-fmu host-env``.

Three kinds of host (docs/vehicle-integration.md, section 1):

- **standalone FMUs** (``vga-fmu build --standalone``) need nothing: each carries its
  own libpython and standard library and a loader that starts them isolated from
  the host's environment (or uses the interpreter already in the process);
- **a tool that embeds its own Python** (3.10 or later; fmpy, a Python-scripted tool)
  needs nothing either: the FMUs run in that interpreter;
- **ordinary FMUs in a host without Python** (Simulink, CarMaker, a C tool): their
  binary is pythonfmu's, which embeds a Python interpreter but neither links nor
  opens libpython, so the tool's process must be given libpython's symbols
  (``LD_PRELOAD``) and, where the interpreter would find another Python's standard
  library, ``PYTHONHOME``. Set them in the tool's launcher only (``env LD_PRELOAD=...
  tool``), never exported from a shell: an exported ``LD_PRELOAD`` of libpython 3.11
  turns every other Python started from that shell into 3.11 and overrides a tool's
  own embedded Python. Everything else the FMUs run is bundled in their ``resources/``
  (the ``vga_fmu`` package and pythonfmu's Python part; the model code imports only
  the standard library), so the interpreter needs neither pythonfmu nor numpy.

:func:`interpreter_facts` reads what matters of one interpreter (this one, or
another by its path), :func:`host_environment` turns it into the variables an ordinary
FMU's host process needs, :func:`launcher_line` into the line that starts a tool with
them, :func:`environment_warnings` says what in the current environment would break a
host, and :func:`check_c_host` loads ``VgaActuator.fmu`` (ordinary or standalone) through
the project's C host (``tests/c_host/host.c``, a complete FMI 2.0 co-simulation host) in
a clean environment holding only those variables (none for a standalone FMU) and
compares its force with the in-process library.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from .checks import CheckResult

#: run by the interpreter in question; prints its facts as JSON
_PROBE = r"""
import json, os, sys, sysconfig
from importlib import metadata
def version(name):
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None
libdir = sysconfig.get_config_var("LIBDIR") or ""
lib = None
for key in ("INSTSONAME", "LDLIBRARY"):
    name = sysconfig.get_config_var(key) or ""
    if (".so" in name or name.endswith(".dylib")) and os.path.isfile(os.path.join(libdir, name)):
        lib = os.path.join(libdir, name)
        break
paths = sysconfig.get_paths()
print(json.dumps({
    "executable": sys.executable, "version": "%d.%d.%d" % sys.version_info[:3],
    "base_prefix": sys.base_prefix, "prefix": sys.prefix, "venv": sys.prefix != sys.base_prefix,
    "libpython": lib, "shared": bool(sysconfig.get_config_var("Py_ENABLE_SHARED")) or os.name == "nt",
    "libdir": libdir, "purelib": paths["purelib"], "platlib": paths["platlib"],
    "pythonfmu": version("pythonfmu"), "numpy": version("numpy"), "platform": sys.platform,
}))
"""

#: the lowest Python the FMU binaries run on (stable ABI, built on 3.11; docs/vehicle-integration.md)
MIN_PYTHON = (3, 10)


def interpreter_facts(python=None) -> dict:
    """Facts of the interpreter ``python`` (a path; default: this one) as a dict.

    Keys: ``executable``, ``version``, ``base_prefix`` (PYTHONHOME), ``prefix``, ``venv``,
    ``libpython`` (the shared library's path, None for a static build), ``shared``,
    ``purelib``/``platlib`` (its site-packages), ``pythonfmu``/``numpy`` (installed
    versions or None), ``platform``.

    Raises
    ------
    OSError
        ``python`` cannot be run or does not answer.
    """
    exe = python or sys.executable
    out = subprocess.run([str(exe), "-I", "-c", _PROBE], capture_output=True, text=True, timeout=60)
    if out.returncode != 0:
        raise OSError(f"{exe}: the interpreter did not answer (exit {out.returncode}): {out.stderr.strip()[-500:]}")
    return json.loads(out.stdout)


def host_environment(facts: dict) -> dict:
    """The environment variables a non-Python host's process needs for interpreter ``facts``.

    Linux: ``LD_PRELOAD`` (libpython), ``PYTHONHOME`` (its standard library) and, for a
    virtual environment, ``PYTHONPATH`` (its site-packages). Windows: ``PATH`` gets the
    folder of ``python3.dll``, plus the same ``PYTHONHOME``/``PYTHONPATH``.

    Raises
    ------
    ValueError
        the interpreter has no shared libpython (a static build cannot host pythonfmu FMUs).
    """
    env = {}
    if facts["platform"].startswith("win"):
        env["PATH"] = facts["base_prefix"] + os.pathsep + "%PATH%"
    else:
        if not facts["libpython"]:
            raise ValueError(f"{facts['executable']} has no shared libpython (LIBDIR {facts['libdir']}): a "
                             "statically linked Python cannot host pythonfmu FMUs; use one built with "
                             "--enable-shared (e.g. the distribution's python3)")
        env["LD_PRELOAD"] = facts["libpython"]
    env["PYTHONHOME"] = facts["base_prefix"]
    if facts["venv"]:
        paths = [facts["purelib"]] + ([facts["platlib"]] if facts["platlib"] != facts["purelib"] else [])
        env["PYTHONPATH"] = os.pathsep.join(paths)
    return env


def shell_lines(env: dict, windows: bool = False) -> list[str]:
    """``export NAME=value`` (``set NAME=value`` for cmd.exe) lines for ``env``."""
    if windows:
        return [f"set {k}={v}" for k, v in env.items()]
    return [f"export {k}={shlex.quote(v)}" for k, v in env.items()]


def launcher_line(env: dict, windows: bool = False) -> str:
    """The line that starts a tool with ``env`` for its process only (``TOOL`` stands for the tool's
    command); cmd.exe: the ``set`` lines of a launcher ``.bat`` file, then ``TOOL``."""
    if windows:
        return " & ".join(shell_lines(env, windows=True) + ["TOOL"])
    return "env " + " ".join(f"{k}={shlex.quote(v)}" for k, v in env.items()) + " TOOL"


def environment_warnings(facts: dict, environ=None) -> list[str]:
    """What in ``environ`` (default: this process's) would break a host of ordinary FMUs or other Pythons."""
    environ = os.environ if environ is None else environ
    out = []
    ver = ".".join(facts["version"].split(".")[:2])
    home = environ.get("PYTHONHOME")
    if home:
        stdlib = Path(home.split(os.pathsep)[0]) / "lib" / f"python{ver}"
        if not (stdlib / "encodings" / "__init__.py").is_file():
            out.append(f"PYTHONHOME={home} holds no Python {ver} standard library ({stdlib}/encodings): a host "
                       "process that starts an ordinary FMU's interpreter with it ends with exit 1 ('No module "
                       "named encodings'); unset it (standalone FMUs ignore it)")
    pre = environ.get("LD_PRELOAD", "")
    if "libpython" in pre:
        out.append(f"LD_PRELOAD={pre} is exported: every Python started from this environment loads that "
                   "libpython (python3.12 reports 3.11); set it in the tool's launcher only")
    return out


def report(facts: dict, environ=None) -> list[str]:
    """The human-readable lines of ``vga-fmu host-env`` (comments, then the launcher line)."""
    v = tuple(int(x) for x in facts["version"].split(".")[:2])
    windows = facts["platform"].startswith("win")
    lines = ["# standalone FMUs (vga-fmu build --standalone, Linux x86_64): the host needs nothing - copy the "
             "file, load it",
             "# a tool that embeds its own Python (3.10 or later): nothing - the FMUs run in that interpreter",
             "# ordinary FMUs in a tool without Python: start the tool with the line below (its process only; "
             "never export these variables)",
             f"# interpreter: {facts['executable']} (Python {facts['version']}"
             + (f", a virtual environment of {facts['base_prefix']})" if facts["venv"] else ")")]
    if v < MIN_PYTHON:
        lines.append(f"# WARNING: the FMU binaries need Python >= {MIN_PYTHON[0]}.{MIN_PYTHON[1]}")
    lines.append(f"# libpython: {facts['libpython'] or 'none (static build)'}")
    lines.append(f"# pythonfmu in this interpreter: {facts['pythonfmu'] or 'not installed'}; numpy: "
                 f"{facts['numpy'] or 'not installed'} (neither is needed: each FMU bundles pythonfmu's "
                 "Python part and vga_fmu in resources/, and its model code imports only the standard library)")
    env = host_environment(facts)
    if "PYTHONPATH" in env:
        lines.append("# PYTHONPATH only for packages of this venv that your own Python code in the tool uses; "
                     "these FMUs need none")
    lines.append(launcher_line(env, windows))
    if not windows:
        lines.append("# without LD_PRELOAD: dlopen fails with 'undefined symbol: _Py_NoneStruct'. PYTHONHOME: "
                     "without it the interpreter takes the standard library of the first python3 on the tool's "
                     "PATH, else its own build prefix; a Debian or pyenv libpython works without it unless "
                     "another python3 comes first on PATH (then fmi2Instantiate returns NULL)")
    lines += [f"# WARNING: {w}" for w in environment_warnings(facts, environ)]
    return lines


def is_standalone(fmu) -> bool:
    """True if ``fmu`` carries its own Python runtime (``vga-fmu build --standalone``)."""
    from .fmi.standalone import RUNTIME

    with zipfile.ZipFile(fmu) as z:
        return any(n.startswith(f"resources/{RUNTIME}/") for n in z.namelist())


def _host_c() -> Path | None:
    """tests/c_host/host.c of the source checkout this package runs from, or None."""
    p = Path(__file__).resolve().parents[2] / "tests" / "c_host" / "host.c"
    return p if p.is_file() else None


def c_compiler():
    """The C compiler a host check uses: $CC, cc, gcc or clang on PATH, or None."""
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return shutil.which(cc)
    return None


def check_c_host(env: dict, fmu, *, steps: int = 50, step: float = 1e-3, rtol: float = 1e-9) -> list[CheckResult]:
    """Load ``fmu`` (a ``VgaActuator.fmu``) through the C host in a clean environment: only
    ``PATH=/usr/bin:/bin`` and ``env``. Steps it ``steps`` times on the Fig. 11 case (200 N,
    10 Hz about 350 kg g, alpha = 0.02) and compares ``F_act`` with the in-process library.

    Returns check results ``host_env.compile``, ``host_env.load`` (instantiate, initialise,
    step: exit 0 and one line per step) and ``host_env.F_act`` (largest relative difference).
    """
    import math

    from fmpy import read_model_description

    from .actuator import Actuator
    from .coupling import Coupled
    from .parameters import Hold

    src, cc = _host_c(), c_compiler()
    if src is None or cc is None or not sys.platform.startswith("linux"):
        why = ("no C compiler (cc, gcc, clang or $CC) on PATH" if cc is None else
               "the C host is tests/c_host/host.c of a source checkout, not found here" if src is None else
               "the C host uses dlopen and the linux64 binary")
        return [CheckResult("host_env.c_host", "skip", message=why)]
    from .cosim.backends import extraction_root
    from .fmi.archive import ArchiveError, check_archive, extract

    try:
        check_archive(fmu)  # the master's archive check, before anything reads the FMU
    except ArchiveError as e:
        return [CheckResult("host_env.fmu", "error", message=str(e))]
    results = []
    F0, amp, freq, alpha = 350 * 9.81, 200.0, 10.0, 0.02
    with tempfile.TemporaryDirectory(prefix="vga_fmu_host_env_", dir=extraction_root()) as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        build = subprocess.run([cc, "-O1", "-o", str(tmp / "host"), str(src), "-ldl", "-lm"],
                               capture_output=True, text=True)
        if build.returncode != 0:
            return [CheckResult("host_env.compile", "error", message=build.stderr.strip()[-500:])]
        results.append(CheckResult("host_env.compile", "pass", message=f"{cc} {src.name}",
                                   seconds=time.perf_counter() - t0))
        md = read_model_description(str(fmu))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        (tmp / "fmu").mkdir()
        extract(fmu, tmp / "fmu")  # the master's safe extraction
        binary = tmp / "fmu" / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
        run_env = {"PATH": "/usr/bin:/bin", **env}
        t0 = time.perf_counter()
        run = subprocess.run(
            [str(tmp / "host"), str(binary), md.guid, (tmp / "fmu" / "resources").as_uri(), str(vr["F_ref"]),
             str(vr["alpha"]), str(vr["F_act"]), str(vr["E_elec"]), repr(step), str(steps), repr(F0), repr(amp),
             repr(freq), repr(alpha)], capture_output=True, text=True, env=run_env, timeout=300, cwd=tmp)
        seconds = time.perf_counter() - t0
        rows = [line.split() for line in run.stdout.splitlines()]
        if run.returncode != 0 or len(rows) != steps:
            results.append(CheckResult("host_env.load", "fail", value=f"exit {run.returncode}, {len(rows)} steps",
                                       bound=f"exit 0, {steps} steps",
                                       message=(run.stderr.strip() or "no message")[-500:], seconds=seconds))
            return results
        results.append(CheckResult("host_env.load", "pass", value=f"exit 0, {steps} steps",
                                   message=f"{fmu} in a clean environment with "
                                           f"{', '.join(env) or 'nothing (PATH only)'}",
                                   seconds=seconds))
        act = Coupled(Actuator(hold=Hold()), 2)  # the FMU's coupling and default hold, in this process
        worst = 0.0
        for k, row in enumerate(rows):
            F_ref = F0 + amp * math.sin(2 * math.pi * freq * k * step)
            ref = act.model.evaluate(F_ref, alpha)["F_act"]
            worst = max(worst, abs(float(row[1]) - ref) / (1.0 + abs(ref)))
            act.step((F_ref, alpha), step)
        results.append(CheckResult("host_env.F_act", "pass" if worst <= rtol else "fail", value=f"{worst:.3g}",
                                   bound=f"<= {rtol:g} relative", message="the C host against the in-process library"))
    return results
