"""Standalone FMUs against the ordinary build: size, instantiation, per-step cost, and the hosts table.

    python benchmarks/bench_standalone.py [--fmus fmus] [--repeats 7] [--steps 20000]

Builds (if needed) the ordinary FMUs into FMUS and the standalone VgaActuator into FMUS/standalone,
compiles tests/c_host/multi_host.c (plus, for each other pyenv/system CPython with a shared libpython,
a variant that embeds it), then prints

1. size of each FMU file;
2. instantiation: wall time of a fresh C process that loads VgaActuator, instantiates and initialises
   it and frees it (no step), median over interleaved repeats; ordinary with ``LD_PRELOAD`` of the
   build's libpython, standalone with nothing;
3. per-step cost: (time of STEPS steps - time of none) / STEPS in that C process, interleaved, median;
   and the same in fmpy (this interpreter), setReal + getReal + doStep per step;
4. the hosts table: host / Python in the host / compiled or pure / largest |difference| of F_act,
   E_elec (Fig. 11 case, 1000 steps at 1 ms) to fmpy on the ordinary build / exit status.

Ratios and differences, measured on a shared machine: compare the columns, not absolute times.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HOST_C = ROOT / "tests" / "c_host" / "multi_host.c"
F0, AMP, FREQ, H = 350 * 9.81, 200.0, 10.0, 1e-3


def _extract(fmu: Path, folder: Path) -> list[str]:
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if not folder.exists():
        with zipfile.ZipFile(fmu) as z:
            z.extractall(folder)
    return [str(folder / "binaries" / "linux64" / "VgaActuator.so"), md.guid, (folder / "resources").as_uri(),
            f"{vr['F_ref']}:{F0!r}:{AMP!r},{vr['alpha']}:0:0", f"{vr['F_act']},{vr['E_elec']}"]


def fmpy_run(fmu: Path, steps: int, python: str = sys.executable) -> dict:
    """VgaActuator stepped by fmpy in a fresh process of ``python``: outputs, per-step time, messages."""
    code = r"""
import json, math, sys, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free
fmu, steps, F0, AMP, FREQ, H = sys.argv[1], int(sys.argv[2]), *map(float, sys.argv[3:7])
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
msgs = []
def log(env, name, status, category, message):
    msgs.append(message.decode(errors="replace"))
cb = fmi2CallbackFunctions()
cb.logger = fmi2CallbackLoggerTYPE(log)
cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="VgaActuator", instanceName="b")
t0 = time.perf_counter()
s.instantiate(callbacks=cb, loggingOn=True)
s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
t_inst = time.perf_counter() - t0
ins, outs, rows = [vr["F_ref"], vr["alpha"]], [vr["F_act"], vr["E_elec"]], []
t0 = time.perf_counter()
for k in range(steps):
    t = k * H
    s.setReal(ins, [F0 + AMP * math.sin(2 * math.pi * FREQ * t), 0.0])
    rows.append(s.getReal(outs))
    s.doStep(t, H)
t_step = (time.perf_counter() - t0) / steps
maps = open("/proc/self/maps").read()
print(json.dumps({"rows": rows, "step": t_step, "inst": t_inst, "msgs": msgs, "python": sys.version.split()[0],
                  "own_libpython": "python-runtime/lib/libpython" in maps}))
s.terminate(); s.freeInstance()
"""
    r = subprocess.run([python, "-c", code, str(fmu), str(steps), repr(F0), repr(AMP), repr(FREQ), repr(H)],
                       capture_output=True, text=True, timeout=900, cwd=tempfile.gettempdir())
    if r.returncode != 0:
        return {"exit": r.returncode, "error": r.stderr[-500:]}
    out = json.loads(r.stdout.strip().splitlines()[-1])
    out["exit"] = r.returncode
    return out


#: both FMUs instantiated in one fmpy process, stepped in alternating blocks; prints the median
#: per-step times [ordinary, standalone] (setReal + getReal + doStep)
INTERLEAVED = r"""
import json, math, statistics, sys, time
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
steps = int(sys.argv[3])
slaves = []
for n, fmu in enumerate(sys.argv[1:3]):
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="VgaActuator", instanceName=f"b{n}")
    s.instantiate(); s.setupExperiment(startTime=0.0); s.enterInitializationMode(); s.exitInitializationMode()
    slaves.append((s, [vr["F_ref"], vr["alpha"]], [vr["F_act"], vr["E_elec"]]))
block, times, k = 500, [[], []], [0, 0]
for _ in range(max(2, steps // block)):
    for i, (s, ins, outs) in enumerate(slaves):
        t0 = time.perf_counter()
        for _ in range(block):
            t = k[i] * 1e-3
            s.setReal(ins, [3433.5 + 200.0 * math.sin(2 * math.pi * 10.0 * t), 0.0])
            s.getReal(outs)
            s.doStep(t, 1e-3)
            k[i] += 1
        times[i].append((time.perf_counter() - t0) / block)
print(json.dumps([statistics.median(t) for t in times]))
"""


def c_run(exe: Path, spec: list[str], steps: int, env: dict, wrap=None) -> dict:
    argv = [str(exe), repr(H), str(steps), repr(FREQ), "1", *spec]
    if wrap:
        argv = wrap(argv)
    t0 = time.perf_counter()
    r = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=900)
    wall = time.perf_counter() - t0
    rows = [[float(x) for x in line.split()[3:]] for line in r.stdout.splitlines()]
    return {"exit": r.returncode, "wall": wall, "rows": rows, "stderr": r.stderr}


def path_of(msgs: str) -> str:
    if "per-step code: compiled" in msgs:
        return "compiled"
    if "per-step code: pure" in msgs:
        return "pure"
    return "?"


def other_pythons() -> list[tuple[str, Path]]:
    """(version, prefix) of other CPythons with a shared libpython and headers (embedding variants)."""
    found = []
    for lib in sorted(glob.glob("/root/.pyenv/versions/3.1[0-9]*/lib/libpython3.*.so.1.0")):
        prefix = Path(lib).parent.parent
        ver = Path(lib).name[len("libpython"):-len(".so.1.0")]
        if ver != f"{sys.version_info.major}.{sys.version_info.minor}" and (prefix / "include" / f"python{ver}").is_dir():
            found.append((ver, prefix))
    return found


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmus", default=str(ROOT / "fmus"))
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--venv", action="append", default=[],
                    help="the python of a venv with fmpy (another CPython) for the hosts table; repeatable")
    args = ap.parse_args(argv)

    from vga_fmu.fmi.build import build_all as build_ordinary
    from vga_fmu.fmi.standalone import build_all, libpython, no_python_command

    fmus = Path(args.fmus)
    ordinary = build_ordinary(fmus, ["VgaActuator"], progress=lambda _m: None)[0]
    standalone = build_all(fmus / "standalone", ["VgaActuator"], progress=lambda _m: None, ordinary_dir=fmus)[0]
    print(f"size: ordinary {ordinary.stat().st_size / 1e6:.2f} MB, standalone {standalone.stat().st_size / 1e6:.2f} MB")

    tmp = Path(tempfile.mkdtemp(prefix="bench_standalone_"))
    exe = tmp / "multi_host"
    subprocess.run(["cc", "-O2", "-o", str(exe), str(HOST_C), "-ldl", "-lm"], check=True)
    spec_o, spec_s = _extract(ordinary, tmp / "o"), _extract(standalone, tmp / "s")
    env_o = {"LD_PRELOAD": str(libpython())}

    # instantiation and per-step cost in the C host, interleaved
    # fresh processes: the standalone's interpreter starts from the FMU's own files, the ordinary one's from
    # the machine's; the C host's per-step cost differs by where the interpreter was started (below)
    inst = {"ordinary": [], "standalone": []}
    full = {"ordinary": [], "standalone": []}
    for _ in range(args.repeats):
        for kind, spec, env in (("ordinary", spec_o, env_o), ("standalone", spec_s, {})):
            r0 = c_run(exe, spec, 0, env)
            r1 = c_run(exe, spec, args.steps, env)
            assert r0["exit"] == 0 and r1["exit"] == 0, (r0["stderr"], r1["stderr"])
            inst[kind].append(r0["wall"])
            full[kind].append(r1["wall"])
    print("C host (fresh process: dlopen + instantiate + initialise + free), median of", args.repeats)
    for kind in inst:
        i = statistics.median(inst[kind])
        st = (statistics.median(full[kind]) - i) / args.steps
        print(f"  {kind:10s}  instantiation process {i * 1e3:7.1f} ms   per step {st * 1e6:6.2f} us")
    ratio_i = statistics.median(inst["standalone"]) / statistics.median(inst["ordinary"])
    ratio_s = ((statistics.median(full["standalone"]) - statistics.median(inst["standalone"]))
               / (statistics.median(full["ordinary"]) - statistics.median(inst["ordinary"])))
    print(f"  standalone / ordinary: instantiation {ratio_i:.3f}, per step {ratio_s:.3f}")

    r = subprocess.run([sys.executable, "-c", INTERLEAVED, str(ordinary), str(standalone), str(args.steps)],
                       capture_output=True, text=True, timeout=1800, cwd=tempfile.gettempdir())
    assert r.returncode == 0, r.stderr[-2000:]
    o, s_ = json.loads(r.stdout.strip().splitlines()[-1])
    print("fmpy, both FMUs in one process (this interpreter), blocks of 500 steps interleaved, median")
    print(f"  ordinary    per step {o * 1e6:6.2f} us")
    print(f"  standalone  per step {s_ * 1e6:6.2f} us")
    print(f"  standalone / ordinary: per step {s_ / o:.3f}")
    fo, fs = [], []
    for _ in range(args.repeats):
        fo.append(fmpy_run(ordinary, 10))
        fs.append(fmpy_run(standalone, 10))
    print(f"fmpy, instantiate + initialise of the first instance of a fresh process, median of {args.repeats}")
    print(f"  ordinary {statistics.median(r['inst'] for r in fo) * 1e3:7.2f} ms, standalone "
          f"{statistics.median(r['inst'] for r in fs) * 1e3:7.2f} ms, ratio "
          f"{statistics.median(b['inst'] / a['inst'] for a, b in zip(fo, fs)):.3f}")

    # the hosts table
    ref = fmpy_run(ordinary, 1000)["rows"]

    def diff(rows):
        if len(rows) != len(ref):
            return "-"
        return f"{max(abs(a - b) for g, r in zip(rows, ref) for a, b in zip(g, r)):.3g}"

    table = []
    ver = sys.version.split()[0]
    in_ns = os.geteuid() == 0
    if in_ns:
        r = c_run(exe, spec_s, 1000, {}, wrap=no_python_command)
        table.append(("C host, mount namespace without any Python, env -i", "none", "standalone",
                      path_of(r["stderr"]), diff(r["rows"]), r["exit"]))
        r = c_run(exe, spec_o, 1000, {}, wrap=no_python_command)
        table.append(("C host, mount namespace without any Python, env -i", "none", "ordinary",
                      path_of(r["stderr"]), diff(r["rows"]), r["exit"]))
    for kind, spec in (("standalone", spec_s), ("ordinary", spec_o)):
        r = c_run(exe, spec, 1000, {})
        table.append(("C host, env -i", "none", kind, path_of(r["stderr"]), diff(r["rows"]), r["exit"]))
        r = c_run(exe, spec, 1000, env_o)
        table.append(("C host, LD_PRELOAD libpython (not started)", ver, kind, path_of(r["stderr"]),
                      diff(r["rows"]), r["exit"]))
        r = c_run(exe, spec, 1000, {**env_o, "PYTHONHOME": "/root/.pyenv/versions/3.10.13"})
        table.append(("C host, LD_PRELOAD + PYTHONHOME of 3.10", ver, kind, path_of(r["stderr"]),
                      diff(r["rows"]), r["exit"]))
    for pyver, prefix in other_pythons():
        emb = tmp / f"embed_{pyver}"
        b = subprocess.run(["cc", "-O2", "-DEMBED_PYTHON", f"-I{prefix}/include/python{pyver}", "-o", str(emb),
                            str(HOST_C), f"-L{prefix}/lib", f"-lpython{pyver}", f"-Wl,-rpath,{prefix}/lib",
                            "-ldl", "-lm"], capture_output=True, text=True)
        if b.returncode != 0:
            continue
        for kind, spec in (("standalone", spec_s), ("ordinary", spec_o)):
            r = c_run(emb, spec, 1000, {"PYTHONHOME": str(prefix)})
            table.append((f"C host embedding Python {pyver}", pyver, kind, path_of(r["stderr"]), diff(r["rows"]),
                          r["exit"]))
    for python in [sys.executable, *args.venv]:
        for kind, fmu in (("standalone", standalone), ("ordinary", ordinary)):
            r = fmpy_run(fmu, 1000, python)
            if r["exit"] != 0:
                table.append((f"fmpy ({Path(python).parent.parent.name})", "?", kind, "?", "-", r["exit"]))
                continue
            table.append((f"fmpy{' (own libpython loaded!)' if r['own_libpython'] else ''}", r["python"], kind,
                          path_of(" ".join(r["msgs"])), diff(r["rows"]), r["exit"]))
    print("\n| host | Python in the host | FMU | per-step code | max |difference| to fmpy on the ordinary "
          "build (F_act, E_elec) | exit |")
    print("|---|---|---|---|---|---|")
    for row in table:
        print("| " + " | ".join(str(x) for x in row) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
