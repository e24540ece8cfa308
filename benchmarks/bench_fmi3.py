#!/usr/bin/env python3
"""Per-step cost of the FMI 2.0 and FMI 3.0 builds of VgaActuator, and of both in the master.

    python benchmarks/bench_fmi3.py [--t-stop 2] [--repeat 5] [--master-stop 3]

One process, interleaved rounds, best of --repeat. Each build is driven as a C host or
the master's fmu backend drives it: per 1 ms step one set call of both inputs
(fmi2SetReal / fmi3SetFloat64), one doStep (fmi2DoStep / fmi3DoStep), one get call of
the seven outputs (fmi2GetReal / fmi3GetFloat64), with fmpy's raw ctypes functions on
arrays built once (:class:`bench_actuator.LowLevel` for FMI 2.0, :class:`LowLevel3` the
same for FMI 3.0), on the Fig. 11 input (10 Hz, 200 N around m_l g; alpha a 2 Hz,
0.1 rad sine). Both builds run the same compiled per-step code; the difference is the
FMI layer (pythonfmu 0.7 vs pythonfmu3 0.3.4). It prints us per step, the FMI 3.0 /
FMI 2.0 ratio and the real-time factor at 1 ms, and checks that both builds gave the
same F_act bit for bit. It also times the two slave classes the binaries loaded,
called directly in Python (``set_real``, ``do_step``, ``get_real``): the per-step cost
without the FMI C layer, so the difference of the FMI layers shows.

It then runs scenarios/quarter_car_iso8608_C.yaml (--master-stop seconds) through the
master with every component FMI 2.0 and with every component FMI 3.0 (``*.fmi=3``) and
prints the real-time factor of the stepping loop of each (best of --repeat) and their
ratio; FMI 3.0 components pass through one small Python adapter per call
(:class:`vga_fmu.cosim.fmi3.Fmu3Component`).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_actuator import OUTPUTS, LowLevel  # noqa: E402  (the FMI 2.0 driver)
import bench_actuator  # noqa: E402

bench_actuator.clock = time.perf_counter  # the wall clock, as this file's FMI 3.0 driver times

from vga_fmu.parameters import default  # noqa: E402


class LowLevel3:
    """:class:`bench_actuator.LowLevel` for an FMI 3.0 build: one fmi3SetFloat64 of both inputs,
    one fmi3DoStep, one fmi3GetFloat64 of the seven outputs per step, raw ctypes functions."""

    def __init__(self, path, inputs, outputs):
        import ctypes

        from fmpy import extract, read_model_description
        from fmpy.fmi3 import FMU3Slave, fmi3Float64, fmi3ValueReference

        md = read_model_description(str(path))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        f = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench3")
        f.instantiate()
        f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()
        self.fmu = f
        raw = f._functions
        self.call = (f.component, raw["fmi3SetFloat64"], raw["fmi3GetFloat64"], raw["fmi3DoStep"])
        self.vin = (fmi3ValueReference * 2)(*[vr[k] for k in inputs])
        self.vout = (fmi3ValueReference * 7)(*[vr[k] for k in outputs])
        self.uin, self.yout = (fmi3Float64 * 2)(), (fmi3Float64 * 7)()
        self.flags = [ctypes.c_bool() for _ in range(3)]
        self.last = ctypes.c_double()
        self.refs = tuple(ctypes.byref(x) for x in self.flags) + (ctypes.byref(self.last),)
        self.t = 0.0

    def run(self, n, h=1e-3, alpha_amp=0.1):
        """(wall seconds, first output after each step) of n steps (as LowLevel.run)."""
        c, set3, get3, step3 = self.call
        vin, vout, uin, yout = self.vin, self.vout, self.uin, self.yout
        ev, term, early, last = self.refs
        F0, w = default("m_l") * default("g"), 2 * math.pi
        t, first = self.t, []
        t0 = time.perf_counter()
        for _ in range(n):
            uin[0] = F0 + 200.0 * math.sin(w * 10.0 * t)
            uin[1] = alpha_amp * math.sin(w * 2.0 * t)
            if set3(c, vin, 2, uin, 2) > 1 or step3(c, t, h, True, ev, term, early, last) > 1 \
                    or get3(c, vout, 7, yout, 7) > 1:
                raise RuntimeError(f"an FMI 3.0 call failed at t = {t}")
            first.append(yout[0])
            t += h
        wall = time.perf_counter() - t0
        self.t = t
        return wall, first

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


class InProcess:
    """The slave class an FMU's binary loaded, instantiated and called directly in Python (set_real,
    do_step, get_real as the binary calls them): the per-step cost without the FMI C layer."""

    def __init__(self, module, name="VgaActuator"):
        cls = getattr(sys.modules[module], name)
        self.slave = s = cls(instance_name="inproc", resources=None)
        s.enter_initialization_mode()
        s.exit_initialization_mode()
        self.vin = [s._names.index(k) for k in ("F_ref", "alpha")]
        self.vout = [s._names.index(k) for k in OUTPUTS]
        self.t = 0.0

    def run(self, n, h=1e-3, alpha_amp=0.1):
        s, vin, vout = self.slave, self.vin, self.vout
        F0, w = default("m_l") * default("g"), 2 * math.pi
        t, first = self.t, []
        t0 = time.perf_counter()
        for _ in range(n):
            s.set_real(vin, [F0 + 200.0 * math.sin(w * 10.0 * t), alpha_amp * math.sin(w * 2.0 * t)])
            if not s.do_step(t, h):
                raise RuntimeError(f"a step failed at t = {t}")
            first.append(s.get_real(vout)[0])
            t += h
        wall = time.perf_counter() - t0
        self.t = t
        return wall, first

    def free(self):
        pass


def per_step(t_stop=2.0, repeat=5):
    """{label: best us per step}, and whether both builds gave the same F_act on every run."""
    from vga_fmu.fmi.build import build_all

    (p2,) = build_all(ROOT / "fmus", ["VgaActuator"], progress=lambda _m: None)
    (p3,) = build_all(ROOT / "fmus" / "fmi3", ["VgaActuator"], progress=lambda _m: None, fmi=3)
    n = int(round(t_stop / 1e-3))
    subjects = {"FMI 2.0 (pythonfmu 0.7)": LowLevel(p2, ("F_ref", "alpha"), OUTPUTS),
                "FMI 3.0 (pythonfmu3 0.3.4)": LowLevel3(p3, ("F_ref", "alpha"), OUTPUTS)}
    # the same classes the binaries loaded (the loader scripts' modules), called in Python
    subjects["FMI 2.0 class, in-process"] = InProcess("vga_actuator_fmu")
    subjects["FMI 3.0 class, in-process"] = InProcess("vga_actuator_fmu_fmi3")
    best = {k: math.inf for k in subjects}
    same = True
    try:
        for _ in range(repeat):
            got = {}
            for k, s in subjects.items():
                wall, got[k] = s.run(n)
                best[k] = min(best[k], wall / n * 1e6)
            first = next(iter(got.values()))
            same = same and all(v == first for v in got.values())
    finally:
        for s in subjects.values():
            s.free()
    return best, same


def master(stop=3.0, repeat=3):
    """Real-time factor of the quarter-car scenario's stepping loop, all FMI 2.0 and all FMI 3.0."""
    from vga_fmu.cosim import run_scenario

    sc = ROOT / "scenarios" / "quarter_car_iso8608_C.yaml"
    best = {"FMI 2.0": 0.0, "FMI 3.0": 0.0}
    results = {}
    for _ in range(repeat):
        for label, over in (("FMI 2.0", {}), ("FMI 3.0", {"*.fmi": 3})):
            r = run_scenario(sc, overrides={"simulation.stop_time": stop, **over}, fmu_dir=ROOT / "fmus",
                             plots=False)
            best[label] = max(best[label], r.summary["real_time_factor"])
            results[label] = r.metrics
    return best, results["FMI 2.0"] == results["FMI 3.0"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-stop", type=float, default=2.0, help="simulated time per round [s]")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--master-stop", type=float, default=3.0,
                    help="simulated time of the quarter-car scenario runs [s] (0: skip)")
    args = ap.parse_args(argv)
    try:  # one core: the numbers do not depend on what else the machine runs on the other
        import os

        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[-1]})
    except (AttributeError, OSError):
        pass
    best, same = per_step(args.t_stop, args.repeat)
    print(f"VgaActuator at 1 ms, {args.t_stop:g} s per round, best of {args.repeat} "
          "(set 2 inputs + doStep + get 7 outputs per step, raw FMI calls):")
    print(f"{'build':<30} {'us/step':>9} {'RTF':>8}")
    for k, us in best.items():
        print(f"{k:<30} {us:9.2f} {1e3 / us:8.1f}")
    u2, u3, c2, c3 = best.values()
    print(f"FMI 3.0 / FMI 2.0 per step: {u3 / u2:.3f} ({u3 - u2:+.2f} us); in-process classes: "
          f"{c3 / c2:.3f}; F_act bit for bit equal in all four: {same}")
    print(f"FMI layer per step (FMU minus its class in-process): FMI 2.0 {u2 - c2:.2f} us, FMI 3.0 {u3 - c3:.2f} us")
    if args.master_stop > 0:
        rtf, same_m = master(args.master_stop, max(1, min(args.repeat, 3)))
        print(f"\nquarter_car_iso8608_C.yaml through the master, {args.master_stop:g} s "
              "(two cars: QuarterCar, VgaActuator, Skyhook, passive QuarterCar, at 1 ms):")
        for k, v in rtf.items():
            print(f"  {k}: RTF {v:.1f}")
        print(f"  FMI 3.0 / FMI 2.0 RTF: {rtf['FMI 3.0'] / rtf['FMI 2.0']:.3f}; metrics equal: {same_m}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
