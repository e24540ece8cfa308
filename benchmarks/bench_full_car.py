#!/usr/bin/env python3
"""Real-time factor of the VGA car alone through the master.

    python benchmarks/bench_full_car.py [--stop 5] [--repeat 3] [--cpu N] [--json FILE] [--split]

The built-in wiring ``full_car``: FullCar, four VgaActuator instances and the
FullCarController, every component at the 1 ms communication step
(Gauss-Seidel), on the ISO 8608 class C road at 80 km/h of
scenarios/full_car_iso8608_C.yaml (left/right seeds 1 and 2, rear wheels
delayed by wheelbase / speed). Prints the real-time factor (simulated seconds
per wall second of the stepping loop, best and median of --repeat runs) of the
``fmu`` backend (the FMUs through fmpy) and the ``direct`` backend (the same
slave classes in-process, no FMI C layer). Pinned to one core (--cpu,
default the first allowed).

On a shared machine the wall clock counts the time other processes hold the
core; so it also prints the real-time factor on the CPU time of the stepping
loop (``time.thread_time``: what an otherwise idle core gives) and the cost of
a 1 ms step of the car against that of the trivial pythonfmu FMU of
benchmarks/bench_actuator.py (2 inputs, 7 outputs, y = 2 u), stepped in the
same process in rounds interleaved with the car's: ratios, not absolute times.
With --split, also where a step of the direct backend goes: the CPU time of
each component's do_step, get_real and set_real (all its instances), and the
cost of the master's own loop on the fmu backend (the same run with the
components' step calls made no-ops).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

import time  # noqa: E402

from vga_fmu.cosim import algorithm, run_scenario  # noqa: E402

_CPU: list = []  # CPU seconds of each Master.run (the stepping loop that wall_time_run_s times)


def _timed_run(run):
    def timed(self, progress=None):
        t0 = time.thread_time()
        try:
            return run(self, progress)
        finally:
            _CPU.append(time.thread_time() - t0)
    return timed


algorithm.Master.run = _timed_run(algorithm.Master.run)

D = 2.888 / (80 / 3.6)  # s: wheelbase / speed, the rear wheels' delay


def scenario(stop: float) -> dict:
    road = lambda seed, delay: {"iso8608": {"class": "C", "speed_kmh": 80, "duration": 12.0, "seed": seed,
                                            "delay": delay}}
    return {"name": "bench_full_car", "wiring": "full_car",
            "inputs": {"car.z_r_FL": road(1, 0.0), "car.z_r_FR": road(2, 0.0),
                       "car.z_r_RL": road(1, D), "car.z_r_RR": road(2, D)},
            "simulation": {"stop_time": stop, "step": 1e-3},
            "record": {"interval": 1e-3, "variables": ["car.a_seat", "car.roll", "vga_FL.E_elec"]}}


def _time(stop, backend, repeat, fmu_dir, trivial=None):
    """Best and median RTF of ``repeat`` runs; with ``trivial`` (a bench_actuator.LowLevel) a round of
    the trivial FMU after each run, for the ratio of the car's step to the trivial FMU's."""
    rtf, walls, cpus, floor = [], [], [], []
    n = round(stop / 1e-3)
    for _ in range(repeat):
        r = run_scenario(scenario(stop), backend=backend, fmu_dir=fmu_dir, plots=False)
        rtf.append(r.summary["real_time_factor"])
        walls.append(r.summary["wall_time_run_s"])
        cpus.append(_CPU[-1])
        if trivial is not None:
            t0 = time.thread_time()
            trivial.run(n)
            floor.append(time.thread_time() - t0)
    out = {"rtf_best": max(rtf), "rtf_median": statistics.median(rtf), "wall_best_s": min(walls),
           "per_step_us": 1e6 * min(walls) / n, "rtf_cpu": stop / min(cpus), "cpu_per_step_us": 1e6 * min(cpus) / n}
    if floor:
        out["trivial_cpu_per_step_us"] = 1e6 * min(floor) / n
        out["x_trivial"] = min(cpus) / min(floor)
    return out


def split(stop: float, fmu_dir: str) -> dict:
    """CPU microseconds per 1 ms step of each slave class's FMI calls (do_step, get_real, set_real, all
    instances) in the ``direct`` backend, and of the whole stepping loop: where the car's step goes.
    The timers wrap each call (about a microsecond of their own per call, counted in)."""
    from vga_fmu.fmi.models.full_car_controller_fmu import FullCarController
    from vga_fmu.fmi.models.full_car_fmu import FullCar
    from vga_fmu.fmi.models.vga_actuator_fmu import VgaActuator

    spent: dict = {}
    saved = []
    for cls in (FullCar, FullCarController, VgaActuator):
        for name in ("do_step", "get_real", "set_real"):
            f = cls.__dict__.get(name, getattr(cls, name))
            saved.append((cls, name, cls.__dict__.get(name)))
            key = (cls.__name__, name)
            spent[key] = 0.0

            def timed(self, *a, _f=f, _key=key):
                t0 = time.thread_time()
                try:
                    return _f(self, *a)
                finally:
                    spent[_key] += time.thread_time() - t0
            setattr(cls, name, timed)
    try:
        run_scenario(scenario(stop), backend="direct", fmu_dir=fmu_dir, plots=False)
    finally:
        for cls, name, f in saved:
            if f is None:
                delattr(cls, name)
            else:
                setattr(cls, name, f)
    n = round(stop / 1e-3)
    return {"loop_us": 1e6 * _CPU[-1] / n, "calls_us": {f"{c}.{m}": 1e6 * v / n for (c, m), v in spent.items()}}


def master_alone(stop: float, fmu_dir: str) -> float:
    """CPU microseconds per 1 ms step of the master's own loop on the fmu backend: the same run with each
    component's step calls (read_pre, gs_step) made no-ops after the components are opened and bound, so
    that what remains is the loop, the external inputs, the events and the recorder."""
    real = algorithm.Master._run

    def hollow(self, progress=None):
        for c in self.comps.values():
            c.gs_step = lambda t, h: None
            c.read_pre = lambda t: None
        return real(self, progress)

    algorithm.Master._run = hollow
    try:
        run_scenario(scenario(stop), backend="fmu", fmu_dir=fmu_dir, plots=False)
    finally:
        algorithm.Master._run = real
    return 1e6 * _CPU[-1] / round(stop / 1e-3)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop", type=float, default=5.0, help="simulated time per run [s]")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fmu-dir", default=str(ROOT / "fmus"))
    ap.add_argument("--cpu", type=int, default=None)
    ap.add_argument("--json", default=None)
    ap.add_argument("--split", action="store_true",
                    help="also the CPU time per step of each component's FMI calls (direct backend, one run)")
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        cpu = args.cpu if args.cpu is not None else min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        where = f"pinned to core {cpu} of {os.cpu_count()}"
    else:  # pragma: no cover
        where = "not pinned"
    out = {"components": "FullCar + 4 VgaActuator + FullCarController", "step_s": 1e-3, "stop_s": args.stop,
           "where": where}
    import tempfile

    from bench_actuator import LowLevel, build_trivial

    with tempfile.TemporaryDirectory() as tmp:
        trivial = LowLevel(build_trivial(tmp), ("u1", "u2"), [f"y{j}" for j in range(7)])
        try:
            for backend in ("fmu", "direct"):
                out[backend] = _time(args.stop, backend, args.repeat, args.fmu_dir, trivial)
        finally:
            trivial.free()
    print(f"VGA car (FullCar + 4 VgaActuator + FullCarController) at 1 ms, {args.stop:g} s of class C road, {where}")
    for backend in ("fmu", "direct"):
        r = out[backend]
        print(f"  {backend:6s}  real-time factor {r['rtf_best']:.2f} (median {r['rtf_median']:.2f}), "
              f"{r['per_step_us']:.0f} us per 1 ms step; on CPU time {r['rtf_cpu']:.2f} "
              f"({r['cpu_per_step_us']:.0f} us, {r['x_trivial']:.1f} x the trivial FMU's step)")
    rtf = out["fmu"]["rtf_best"]
    print(f"target: real-time factor of the fmu backend >= 5: {rtf:.2f} ({'met' if rtf >= 5 else 'NOT met'}; "
          f"on CPU time {out['fmu']['rtf_cpu']:.2f})")
    if args.split:
        out["split"] = sp = split(args.stop, args.fmu_dir)
        per = {}
        for name, us in sp["calls_us"].items():
            per[name.split(".")[0]] = per.get(name.split(".")[0], 0.0) + us
        print(f"  direct, CPU us per 1 ms step of each component's do_step + get_real + set_real (all instances), "
              f"of {sp['loop_us']:.0f} us for the loop: "
              + ", ".join(f"{c} {us:.0f}" for c, us in sorted(per.items(), key=lambda kv: -kv[1])))
        sp["master_alone_us"] = master = master_alone(args.stop, args.fmu_dir)
        print(f"  fmu, CPU us per 1 ms step of the master's own loop (the components' step calls made no-ops): "
              f"{master:.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
