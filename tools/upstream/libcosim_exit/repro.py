#!/usr/bin/env python3
"""Reproducer: pythonfmu 0.7's use after free at process exit (issue 8, item 6).

Runs a small co-simulation in libcosimpy (an ``OspSystemStructure.xml`` of two or
three pythonfmu FMUs, a time-series observer, results read back) in fresh Python
processes, one after the other, and counts how each process ended; with
``--valgrind K`` it also runs K of them under valgrind and counts the processes
with an invalid read or write in pythonfmu's ``finalizePythonInterpreter``.

    python tools/upstream/libcosim_exit/repro.py --fmus trivial --runs 50 --valgrind 2
    python tools/upstream/libcosim_exit/repro.py --fmus project --runs 50 --guard host

``--fmus trivial`` builds two trivial pythonfmu FMUs (a source and a gain, no
project code) into a temporary folder with ``pythonfmu build``; ``--fmus
project`` uses ``VgaActuator``, ``QuarterCar`` and ``Skyhook`` from ``--fmu-dir``
(default ``fmus/``, ``python build_fmus.py`` builds them). ``--guard`` chooses what
the process does about the defect:

* ``none``: nothing (the defect; the project FMUs' own guard is switched off
  with ``VGA_FMU_EXIT_GUARD=0``);
* ``host``: the host script calls ``vga_fmu.fmi.exit_guard.install()`` (the
  host-side workaround);
* ``fmu``: each FMU calls ``install()`` when instantiated (the FMU-side
  workaround: what the project FMUs do by default; the trivial FMUs bundle
  ``exit_guard.py`` for it);
* ``exit``: the host flushes its output and leaves with ``os._exit(0)`` (no
  exit handlers at all; what a test harness can do). That skips libcosim's
  clean-up as well: its extraction folder ``/tmp/libcosim_<uuid>`` stays (this
  script removes it after each such run).

The last line printed is a JSON summary. Cause and numbers:
docs/vehicle-integration.md, "libcosim: abort at exit". Not part of the test
suite (it needs many processes); tests/test_libcosim_exit.py runs it a few times.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
GUARD_FILE = ROOT / "src" / "vga_fmu" / "fmi" / "exit_guard.py"

TRIVIAL = {
    "TrivialSource": '''
import math
from pythonfmu import Fmi2Causality, Fmi2Slave, Real
{guard_import}

class TrivialSource(Fmi2Slave):
    """y = sin(2 pi t)"""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        {guard_call}
        self.y = 0.0
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, t, h):
        self.y = math.sin(2.0 * math.pi * (t + h))
        return True
''',
    "TrivialGain": '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real
{guard_import}

class TrivialGain(Fmi2Slave):
    """y = 2 u"""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        {guard_call}
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, t, h):
        self.y = 2.0 * self.u
        return True
''',
}

#: (simulators, connections (from, to)) of each system; the observer records every Real output
SYSTEMS = {
    "trivial": ({"source": "TrivialSource", "gain": "TrivialGain"}, [("source.y", "gain.u")]),
    "project": ({"car": "QuarterCar", "actuator": "VgaActuator", "skyhook": "Skyhook"},
                [("car.alpha", "actuator.alpha"), ("actuator.F_act", "car.F_act"),
                 ("car.v_s", "skyhook.v_s"), ("skyhook.F_ref", "actuator.F_ref")]),
}
STEP = 1e-3  # s
STOP = 1.0  # s

CHILD = r'''
import os, sys
guard = sys.argv[2]
if sys.argv[4] == "numpy":  # as an analysis script would: OpenBLAS and libgfortran free memory at exit
    import numpy
if guard == "host":  # the project's module, loaded from its file (this host imports no vga_fmu)
    import importlib.util
    spec = importlib.util.spec_from_file_location("vga_exit_guard", sys.argv[3])
    exit_guard = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(exit_guard)
    assert exit_guard.install()
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

log_output_level(CosimLogLevel.ERROR)
n = int(round({stop} / {step}))
ex = CosimExecution.from_osp_config_file(sys.argv[1])
obs = CosimObserver.create_time_series()
ex.add_observer(obs)
refs = []
for info in ex.slave_infos():
    for v in ex.slave_variables(info.index):
        if v.type == CosimVariableType.REAL.value and v.causality == 2:  # Real outputs
            obs.start_time_series(info.index, v.reference, CosimVariableType.REAL)
            refs.append((info.index, v.reference))
assert ex.simulate_until(int(round({stop} * 1e9)))
series = [obs.time_series_real_samples(i, r, 1, n)[2] for i, r in refs]
assert all(len(s) == n for s in series)
binaries = 0
if guard == "fmu":
    try:
        import exit_guard  # bundled in the trivial FMUs' resources
    except ImportError:  # the project FMUs: installed by each instance; the module to count with
        import importlib.util
        spec = importlib.util.spec_from_file_location("vga_exit_guard", sys.argv[3])
        exit_guard = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(exit_guard)
if guard in ("host", "fmu"):
    binaries = len(exit_guard.pythonfmu_binaries())
print("done", len(refs), n, "binaries", binaries, flush=True)
if guard == "exit":
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
'''.format(stop=STOP, step=STEP)

#: valgrind's report of an invalid access whose first frame is pythonfmu's finalizePythonInterpreter
INVALID_IN_PYTHONFMU = re.compile(r"Invalid (read|write) of size \d+\n==\d+==    at 0x[0-9A-F]+: finalizePythonInterpreter")


GDB_SCRIPT = """set pagination off
set breakpoint pending on
set $exiting = 0
break _dl_fini
commands
silent
set $exiting = 1
cont
end
break finalizePythonInterpreter
commands
silent
set $a = (char *) $pc + {delta}
printf "FINALIZE exiting=%d pi=%#lx\\n", $exiting, *(unsigned long *)($a + 8)
info symbol $a
cont
end
run
"""


def pystate_delta(fmu: Path) -> int:
    """Address of pythonfmu's static ``pyState`` minus that of ``finalizePythonInterpreter`` in the
    FMU's linux64 binary (from its symbol table, ``nm``)."""
    import zipfile

    with zipfile.ZipFile(fmu) as z, tempfile.TemporaryDirectory() as tmp:
        name = next(n for n in z.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so"))
        so = z.extract(name, tmp)
        syms = dict(reversed(line.split()[::2]) for line in subprocess.run(
            ["nm", "--defined-only", so], capture_output=True, text=True, check=True).stdout.splitlines()
            if len(line.split()) == 3)
    return int(syms["_ZN12_GLOBAL__N_17pyStateE"], 16) - int(syms["finalizePythonInterpreter"], 16)


def gdb_exit_check(text: str) -> tuple[int, int]:
    """From a gdb log of GDB_SCRIPT: (calls of finalizePythonInterpreter at exit (from _dl_fini),
    of those, calls that find pyState still holding a control block, which the static destructor
    has already freed: the stale release). Raises if the computed address is not pyState."""
    calls = stale = 0
    for m in re.finditer(r"^FINALIZE exiting=(\d) pi=(\S+)\n(.*)$", text, re.M):
        if not re.match(r"(_ZN12_GLOBAL__N_17pyStateE|\(anonymous namespace\)::pyState) in section", m.group(3)):
            raise RuntimeError(f"pyState not where expected: {m.group(3)!r}")
        if m.group(1) == "1":
            calls += 1
            stale += m.group(2) not in ("0", "0x0")
    return calls, stale


def build_trivial(out: Path, guard: str) -> Path:
    """Build the two trivial FMUs into ``out`` with ``pythonfmu build``; their folder."""
    fmu_dir = out / "fmus"
    fmu_dir.mkdir(parents=True)
    for name, text in TRIVIAL.items():
        src = out / "src" / name
        src.mkdir(parents=True)
        extra = []
        if guard == "fmu":  # the FMU installs the exit guard itself
            shutil.copy(GUARD_FILE, src / "exit_guard.py")
            extra = [str(src / "exit_guard.py")]
            text = text.format(guard_import="import exit_guard", guard_call="exit_guard.install()")
        else:
            text = text.format(guard_import="", guard_call="pass")
        script = src / f"{name.lower()}.py"
        script.write_text(text)
        subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", str(fmu_dir), *extra],
                       check=True, capture_output=True, cwd=src)
    return fmu_dir


def write_system(out: Path, fmu_dir: Path, kind: str) -> Path:
    """An OspSystemStructure.xml in ``out`` naming the FMUs of ``fmu_dir``; its folder."""
    sims, conns = SYSTEMS[kind]
    sys_dir = out / "system"
    sys_dir.mkdir()
    for model in sims.values():
        shutil.copy(fmu_dir / f"{model}.fmu", sys_dir / f"{model}.fmu")
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">',
             f"  <StartTime>0.0</StartTime>\n  <BaseStepSize>{STEP}</BaseStepSize>\n  <Algorithm>fixedStep</Algorithm>",
             "  <Simulators>"]
    lines += [f'    <Simulator name="{name}" source="{model}.fmu"/>' for name, model in sims.items()]
    lines += ["  </Simulators>", "  <Connections>"]
    for a, b in conns:
        (sa, va), (sb, vb) = a.split("."), b.split(".")
        lines.append(f'    <VariableConnection><Variable simulator="{sa}" name="{va}"/>'
                     f'<Variable simulator="{sb}" name="{vb}"/></VariableConnection>')
    lines += ["  </Connections>", "</OspSystemStructure>"]
    (sys_dir / "OspSystemStructure.xml").write_text("\n".join(lines) + "\n")
    (sys_dir / "child.py").write_text(CHILD)
    return sys_dir


def run_child(sys_dir: Path, guard: str, niceness: int, tool: str = "", numpy: bool = False, timeout: float = 300):
    """One fresh process, under ``tool`` ("", "valgrind" or "gdb"); (exit code, its output,
    the valgrind log or '')."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if guard == "none":  # the project FMUs install the guard themselves unless told not to
        env["VGA_FMU_EXIT_GUARD"] = "0"
    cmd = [sys.executable, str(sys_dir / "child.py"), str(sys_dir), guard, str(GUARD_FILE),
           "numpy" if numpy else "-"]
    log = sys_dir / "valgrind.log"
    if tool == "valgrind":
        log.unlink(missing_ok=True)
        cmd = ["valgrind", f"--log-file={log}", *cmd]
    elif tool == "gdb":
        cmd = ["gdb", "-q", "-batch", "-nx", "-x", str(sys_dir / "exit.gdb"), "--args", *cmd]
    before = set(Path(tempfile.gettempdir()).glob("libcosim_*"))
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=sys_dir, env=env, timeout=timeout,
                           preexec_fn=(lambda: os.nice(niceness)) if niceness else None)
    except subprocess.TimeoutExpired as e:  # counted as "timeout"
        return "timeout", str(e.stdout or "") + str(e.stderr or ""), ""
    finally:
        if guard == "exit":  # os._exit skips libcosim's clean-up too: remove the folder it extracted into
            for left in set(Path(tempfile.gettempdir()).glob("libcosim_*")) - before:
                shutil.rmtree(left, ignore_errors=True)
    return p.returncode, p.stdout + p.stderr, log.read_text() if tool == "valgrind" else ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmus", choices=sorted(SYSTEMS), default="trivial")
    ap.add_argument("--fmu-dir", default=str(ROOT / "fmus"), help="folder of the project FMUs (--fmus project)")
    ap.add_argument("--guard", choices=["none", "host", "fmu", "exit"], default="none")
    ap.add_argument("--numpy", action="store_true", help="the host imports numpy first")
    ap.add_argument("--runs", type=int, default=20, help="plain runs (fresh processes, one at a time)")
    ap.add_argument("--valgrind", type=int, default=0, metavar="K", help="runs under valgrind")
    ap.add_argument("--gdb", type=int, default=0, metavar="K",
                    help="runs under gdb, counting exit-time finalizePythonInterpreter calls that find the "
                         "already destroyed pyState still set (the stale release)")
    ap.add_argument("--nice", type=int, default=10, help="niceness of the child processes")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="libcosim_exit_"))
    try:
        fmu_dir = build_trivial(tmp, args.guard) if args.fmus == "trivial" else Path(args.fmu_dir)
        sys_dir = write_system(tmp, fmu_dir, args.fmus)
        codes: collections.Counter = collections.Counter()
        complete = 0
        binaries = set()
        aborts = []
        for _ in range(args.runs):
            rc, out, _ = run_child(sys_dir, args.guard, args.nice, numpy=args.numpy)
            codes[rc] += 1
            m = re.search(r"^done \d+ \d+ binaries (\d+)$", out, re.M)
            complete += m is not None
            if m:
                binaries.add(int(m.group(1)))
            if rc != 0 and len(aborts) < 3:
                aborts.append(out[-600:])
        vg_flagged = 0
        vg_excerpt = ""
        for _ in range(args.valgrind):
            rc, out, log = run_child(sys_dir, args.guard, args.nice, tool="valgrind", numpy=args.numpy)
            codes[f"valgrind:{rc}"] += 1
            complete += bool(re.search(r"^done ", out, re.M))
            m = INVALID_IN_PYTHONFMU.search(log)
            if m:
                vg_flagged += 1
                if not vg_excerpt:
                    start = log.rfind("\n", 0, m.start()) + 1
                    vg_excerpt = "\n".join(log[start:].splitlines()[:16])
        gdb_calls = gdb_stale = 0
        if args.gdb:
            model = next(iter(SYSTEMS[args.fmus][0].values()))
            (sys_dir / "exit.gdb").write_text(GDB_SCRIPT.format(delta=pystate_delta(sys_dir / f"{model}.fmu")))
        for _ in range(args.gdb):
            rc, out, _ = run_child(sys_dir, args.guard, args.nice, tool="gdb", numpy=args.numpy)
            codes[f"gdb:{rc}"] += 1
            complete += bool(re.search(r"^done ", out, re.M))
            calls, stale = gdb_exit_check(out)
            gdb_calls += calls
            gdb_stale += stale
        summary = {"fmus": args.fmus, "guard": args.guard, "numpy": args.numpy, "runs": args.runs,
                   "exit_codes": {str(k): v for k, v in sorted(codes.items(), key=str)},
                   "clean": codes[0], "complete": complete,
                   "guarded_binaries": sorted(binaries), "valgrind_runs": args.valgrind,
                   "valgrind_invalid_in_finalizePythonInterpreter": vg_flagged,
                   "gdb_runs": args.gdb, "gdb_exit_finalize_calls": gdb_calls, "gdb_stale_releases": gdb_stale}
        for text in aborts:
            print("--- a process that did not exit cleanly, its last output:\n" + text)
        if vg_excerpt:
            print("--- valgrind:\n" + vg_excerpt)
        print(json.dumps(summary))
        return 0
    finally:
        if args.keep:
            print(f"kept {tmp}", file=sys.stderr)
        else:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
