#!/usr/bin/env python3
"""Per-step cost and real-time factor of the VgaActuator FMU at a 1 ms communication step.

    python benchmarks/bench_actuator.py [--fmu fmus/VgaActuator.fmu] [--t-stop 2] [--repeat 5]

Issue 11's measurement: in one process, pinned to one core, interleaved rounds
of a trivial pythonfmu FMU of the same shape (2 inputs, 7 outputs, y = 2u; it
builds it itself: pythonfmu's own per-step floor), VgaActuator with its
compiled per-step code, VgaActuator on its pure-Python sources, and the
in-process cascade behind the coupling both ways. Each FMU is driven as the
master's fmu backend drives it: per 1 ms step one fmi2SetReal of both inputs,
one fmi2DoStep, one fmi2GetReal of the seven outputs, with fmpy's raw ctypes
functions on arrays built once (the cost a C host pays). The input is the
Fig. 11 force reference (10 Hz, 200 N around m_l g) with alpha a 2 Hz, 0.1 rad
sine. It prints us per step, the ratio to the trivial FMU and the RTF.

The clock (--clock) is by default the CPU time of the stepping thread
(``time.thread_time``): on a shared machine the wall clock also counts the
time other processes hold the core, which varies from round to round and
from subject to subject. ``--clock wall`` times with ``time.perf_counter``.

With --rates it also runs the FMU at coarser internal rates (dt_control,
dt_max) and reports, for each, the RTF and the RMS difference in F_act on the
Fig. 11 case against the 1e-4 s five-FMU cascade (vga_fmu.actuator.simulate).

With --quarter-car it also measures the quarter-car scenario through the
co-simulation master (fmu backend, the process pinned to one core):
scenarios/quarter_car_iso8608_C.yaml as shipped (QuarterCar + VgaActuator +
Skyhook + the passive QuarterCar at a 1 ms step), at a 0.5 ms step, and with
the active car alone at 1 ms (QuarterCar + VgaActuator + Skyhook, the loop a
vehicle model runs). RTF = simulated time / wall time of the master's stepping
loop (summary.json's real_time_factor), best of --repeat.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from vga_fmu.parameters import default

ROOT = Path(__file__).resolve().parent.parent
#: the clock of the timed loops (main's --clock): CPU time of this thread, or the wall clock
CLOCKS = {"cpu": time.thread_time, "wall": time.perf_counter}
clock = CLOCKS["cpu"]


def _instance(path, start=None):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for k, v in (start or {}).items():
        fmu.setReal([vr[k]], [float(v)])
    fmu.exitInitializationMode()
    return fmu, vr


OUTPUTS = ("F_act", "P_elec", "E_elec", "gamma", "I", "U", "M_fric")


def run(path, t_stop=2.0, h=1e-3, start=None, alpha_amp=0.1, low_level=False):
    """One run: (wall seconds, list of F_act at the communication points).

    ``low_level``: the raw FMI functions on ctypes arrays built once, as the
    master's fmu backend calls them (:class:`LowLevel`), else fmpy's high-level calls.
    """
    n = int(round(t_stop / h))
    if low_level:
        inst = LowLevel(path, ("F_ref", "alpha"), OUTPUTS, start=start)
        try:
            return inst.run(n, h, alpha_amp)
        finally:
            inst.free()
    F0, w = default("m_l") * default("g"), 2 * math.pi
    fmu, vr = _instance(path, start)
    F_act = []
    vin = [vr["F_ref"], vr["alpha"]]
    vout = [vr[k] for k in OUTPUTS]
    t0 = time.perf_counter()
    for k in range(n):
        t = k * h
        fmu.setReal(vin, [F0 + 200.0 * math.sin(w * 10.0 * t), alpha_amp * math.sin(w * 2.0 * t)])
        fmu.doStep(t, h)
        F_act.append(fmu.getReal(vout)[0])
    wall = time.perf_counter() - t0
    fmu.terminate()
    fmu.freeInstance()
    return wall, F_act


def rms_vs_reference(path, start):
    """RMS F_act difference on the Fig. 11 case (0.2 s, alpha = 0) vs the 1e-4 s cascade."""
    from vga_fmu.actuator import simulate

    F0 = default("m_l") * default("g")
    ref = simulate(lambda t: F0 + 200.0 * math.sin(2 * math.pi * 10.0 * t), lambda t: 0.0, 0.2, h=1e-4)
    _, F = run(path, 0.2, 1e-3, start, alpha_amp=0.0)  # F[k] at t = (k + 1) ms, read after the step
    e = [f - ref["F_act"][10 * (k + 1)] for k, f in enumerate(F[:-1])]
    return math.sqrt(sum(x * x for x in e) / len(e))


QUARTER_CAR = ROOT / "scenarios" / "quarter_car_iso8608_C.yaml"


def quarter_car(repeat=3, stop_time=12.0):
    """[(configuration, best RTF, best loop wall [s])] of the quarter-car scenario through the master."""
    import os

    from vga_fmu.cosim import run_scenario

    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    configs = [
        ("as shipped: 4 FMUs, step 1 ms", {}),
        ("4 FMUs, step 0.5 ms", {"simulation.step": 5e-4, "record.interval": 5e-4}),
    ]
    out = []
    for label, ov in configs:
        ov = dict(ov, **{"simulation.stop_time": stop_time})
        best = None
        for _ in range(repeat):
            s = run_scenario(QUARTER_CAR, overrides=ov, fmu_dir=ROOT / "fmus", plots=False).summary
            if best is None or s["wall_time_run_s"] < best["wall_time_run_s"]:
                best = s
        out.append((label, best["real_time_factor"], best["wall_time_run_s"]))
    # the active car alone (what a vehicle model couples): the quarter_car wiring with the road
    doc = {"wiring": "quarter_car", "inputs": {"car.z_r": {"iso8608": {"class": "C", "speed_kmh": 80,
                                                                     "duration": stop_time, "seed": 1}}},
           "simulation": {"stop_time": stop_time, "step": 1e-3},
           "record": {"interval": 1e-3, "variables": ["car.a_s", "actuator.F_act", "actuator.E_elec"]}}
    best = min((run_scenario(doc, fmu_dir=ROOT / "fmus").summary for _ in range(repeat)),
               key=lambda s: s["wall_time_run_s"])
    out.append(("active car alone: 3 FMUs, step 1 ms", best["real_time_factor"], best["wall_time_run_s"]))
    return out


TRIVIAL = """
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Trivial(Fmi2Slave):
    \"\"\"The shape of VgaActuator (2 inputs, 7 outputs), y = 2 u: pythonfmu's own per-step floor.\"\"\"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u1 = self.u2 = 0.0
        for n in ("u1", "u2"):
            self.register_variable(Real(n, causality=Fmi2Causality.input))
        for j in range(7):
            setattr(self, f"y{j}", 0.0)
            self.register_variable(Real(f"y{j}", causality=Fmi2Causality.output))

    def do_step(self, t, h):
        for j in range(7):
            setattr(self, f"y{j}", 2.0 * (self.u1 if j % 2 == 0 else self.u2))
        return True
"""


def build_trivial(folder) -> Path:
    """Build the trivial FMU (pythonfmu, 2 inputs, 7 outputs, y = 2 u) into ``folder``."""
    from pythonfmu.builder import FmuBuilder

    script = Path(folder) / "trivial_fmu.py"
    script.write_text(TRIVIAL)
    return Path(FmuBuilder.build_FMU(script, dest=folder))


class LowLevel:
    """One instance driven per step by the raw FMI functions (fmpy's ctypes functions, no Python
    wrapper: as the master's fmu backend calls them) on ctypes arrays built once: one
    fmi2SetReal of both inputs, one fmi2DoStep, one fmi2GetReal of the seven outputs."""

    def __init__(self, path, inputs, outputs, pure=False, start=None):
        import os

        from fmpy.fmi2 import fmi2Real, fmi2ValueReference

        old = os.environ.get("VGA_FMU_PURE_PYTHON")
        os.environ["VGA_FMU_PURE_PYTHON"] = "1" if pure else "0"  # read when the bundle loads
        try:
            self.fmu, vr = _instance(path, start)
        finally:
            os.environ.pop("VGA_FMU_PURE_PYTHON") if old is None else os.environ.update(VGA_FMU_PURE_PYTHON=old)
        f = self.fmu
        raw = f._functions
        self.call = (f.component, raw["fmi2SetReal"], raw["fmi2GetReal"], raw["fmi2DoStep"])
        self.vin = (fmi2ValueReference * 2)(*[vr[k] for k in inputs])
        self.vout = (fmi2ValueReference * 7)(*[vr[k] for k in outputs])
        self.uin, self.yout = (fmi2Real * 2)(), (fmi2Real * 7)()
        self.t = 0.0

    def run(self, n, h=1e-3, alpha_amp=0.1):
        """(wall seconds, first output after each step) of n steps: the Fig. 11 reference, the
        second input a 2 Hz sine of amplitude ``alpha_amp``."""
        c, set_real, get_real, do_step = self.call
        vin, vout, uin, yout = self.vin, self.vout, self.uin, self.yout
        F0, w = default("m_l") * default("g"), 2 * math.pi
        t, first = self.t, []
        t0 = clock()
        for _ in range(n):
            uin[0] = F0 + 200.0 * math.sin(w * 10.0 * t)
            uin[1] = alpha_amp * math.sin(w * 2.0 * t)
            if set_real(c, vin, 2, uin) > 1 or do_step(c, t, h, 1) > 1 or get_real(c, vout, 7, yout) > 1:
                raise RuntimeError(f"an FMI call failed at t = {t}")
            first.append(yout[0])
            t += h
        wall = clock() - t0
        self.t = t
        return wall, first

    def free(self):
        import shutil

        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.fmu.unzipDirectory, ignore_errors=True)  # _instance extracted it


def library(pure):
    """The in-process cascade behind the coupling (Coupled(Actuator)), compiled or from the sources."""
    import importlib
    import importlib.util
    import os

    from vga_fmu import compiled

    if not pure:
        from vga_fmu.actuator import Actuator
        from vga_fmu.coupling import Coupled
        return Coupled(Actuator(), 2), compiled.status()["path"]
    # the same sources under another package name, their pure-Python path (vga_fmu.compiled)
    folder = str(Path(compiled.__file__).parent)
    name = "_vga_fmu_bench_pure"
    os.environ["VGA_FMU_PURE_PYTHON"] = "1"
    try:
        spec = importlib.util.spec_from_file_location(name, os.path.join(folder, "__init__.py"),
                                                      submodule_search_locations=[folder])
        pkg = importlib.util.module_from_spec(spec)
        sys.modules[name] = pkg
        spec.loader.exec_module(pkg)
    finally:
        del os.environ["VGA_FMU_PURE_PYTHON"]
    act = importlib.import_module(name + ".actuator")
    cpl = importlib.import_module(name + ".coupling")
    return cpl.Coupled(act.Actuator(), 2), pkg.compiled.status(name)["path"]


def run_coupled(model, n, h=1e-3, t=0.0):
    F0, w = default("m_l") * default("g"), 2 * math.pi
    t0 = clock()
    for k in range(n):
        tk = t + k * h
        u = (F0 + 200.0 * math.sin(w * 10.0 * tk), 0.1 * math.sin(w * 2.0 * tk))
        model.step(u, h)
        model.model.outputs(*u)
    return clock() - t0


def ratios(path, t_stop=2.0, repeat=5):
    """Per-step cost [us] of each subject, best of ``repeat`` rounds run interleaved in this process."""
    import tempfile

    n = int(round(t_stop / 1e-3))
    with tempfile.TemporaryDirectory() as tmp:
        trivial = build_trivial(tmp)
        subjects = {
            "trivial pythonfmu FMU (y = 2u)": LowLevel(trivial, ("u1", "u2"), [f"y{j}" for j in range(7)]),
            "VgaActuator FMU, compiled": LowLevel(path, ("F_ref", "alpha"), OUTPUTS),
            "VgaActuator FMU, pure Python": LowLevel(path, ("F_ref", "alpha"), OUTPUTS, pure=True),
        }
        lib_c, path_c = library(False)
        lib_p, path_p = library(True)
        best = {k: math.inf for k in list(subjects) + ["cascade in-process, compiled", "cascade in-process, pure Python"]}
        for _ in range(repeat):
            for k, s in subjects.items():
                best[k] = min(best[k], s.run(n)[0] / n * 1e6)
            best["cascade in-process, compiled"] = min(best["cascade in-process, compiled"],
                                                       run_coupled(lib_c, n) / n * 1e6)
            best["cascade in-process, pure Python"] = min(best["cascade in-process, pure Python"],
                                                          run_coupled(lib_p, n) / n * 1e6)
        for s in subjects.values():
            s.free()
    return best, (path_c, path_p)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "fmus" / "VgaActuator.fmu"))
    ap.add_argument("--t-stop", type=float, default=2.0, help="simulated time per run [s]")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--clock", choices=tuple(CLOCKS), default="cpu",
                    help="CPU time of the stepping thread (default) or the wall clock")
    ap.add_argument("--rates", action="store_true", help="also try coarser internal rates")
    ap.add_argument("--quarter-car", action="store_true",
                    help="also the quarter-car scenario through the master (fmu backend, one core)")
    args = ap.parse_args(argv)
    global clock
    clock = CLOCKS[args.clock]
    path = Path(args.fmu)
    if not path.exists():
        print(f"{path} not found: run python build_fmus.py first", file=sys.stderr)
        return 1
    import os

    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    best, paths = ratios(path, args.t_stop, args.repeat)
    floor = best["trivial pythonfmu FMU (y = 2u)"]
    print(f"per 1 ms communication step, fmpy low-level calls (set 2 inputs, doStep, get 7 outputs), "
          f"one core, {args.clock} clock, best of {args.repeat} interleaved rounds of {args.t_stop:g} s "
          f"(library paths: {paths[0]}, {paths[1]}):")
    for k, v in best.items():
        print(f"  {k:34s} {v:7.2f} us  {v / floor:5.2f} x trivial  RTF {1e3 / v:7.1f}")
    a, c = best["VgaActuator FMU, compiled"] / floor, best["cascade in-process, compiled"] / floor
    print(f"targets: VgaActuator <= 2.0 x trivial: {a:.2f} ({'met' if a <= 2.0 else 'NOT met'}); "
          f"in-process cascade <= 0.5 x trivial: {c:.2f} ({'met' if c <= 0.5 else 'NOT met'})")
    if args.rates:
        print("dt_control [s]  dt_max [s]  RTF low-level  RTF high-level  RMS F_act vs 1e-4 s cascade, "
              "Fig. 11 at 1 ms [N]")
        for dtc, dtm in ((1e-4, 2e-5), (1e-4, 1e-4), (2e-4, 2e-4), (2.5e-4, 2.5e-4), (4e-4, 4e-4),
                         (5e-4, 5e-4)):
            start = {"dt_control": dtc, "dt_max": dtm}
            lo = min(run(path, args.t_stop, start=start, low_level=True)[0] for _ in range(args.repeat))
            hi = min(run(path, args.t_stop, start=start)[0] for _ in range(args.repeat))
            print(f"{dtc:14.3g}  {dtm:10.3g}  {args.t_stop / lo:13.1f}  {args.t_stop / hi:14.1f}  "
                  f"{rms_vs_reference(path, start):8.2f}")
    if args.quarter_car:
        print(f"quarter car on ISO 8608 class C at 80 km/h through the master (fmu backend, Gauss-Seidel, "
              f"12 s simulated, one core, best of {args.repeat}):")
        for label, rtf, wall in quarter_car(args.repeat):
            print(f"  {label:40s} RTF {rtf:5.2f}  ({wall:.2f} s of stepping)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
