#!/usr/bin/env python3
"""Real-time factor of the co-simulation master on the Fig. 11 scenario, fmu vs direct backend.

    python benchmarks/bench_cosim.py [--scenario scenarios/fig11_force_tracking.yaml] [--repeat 5]
                                     [--cpu N] [--json FILE]

Runs the scenario (five FMUs through fmpy, Gauss-Seidel) with each backend and
prints, per configuration of the step multiples, the real-time factor
(simulated seconds per wall second of the stepping loop, best and median of
--repeat runs), the FMU/direct wall-time ratio and the communication steps
used. The process is pinned to one core (--cpu, default: the first core it
may use). Configurations:

* ``scenario``: the scenario as written (Fig. 11: current controller and drive
  at 1e-4 s, kinematics, force and angle control at 4e-4 s);
* ``outer x2``: the outer loops at 2e-4 s;
* ``single rate``: every component at the base step 1e-4 s;
* ``fmu, high-level calls``: the scenario with fmpy's list-based
  ``setReal``/``getReal``/``doStep`` instead of the low-level calls on
  prebuilt ctypes arrays (what the low-level path saves);
* ``library loop``: :func:`vga_fmu.actuator.simulate` at 1e-4 s, the
  in-process cascade without any master (a floor, not a backend).

Targets: fmu >= 2x real time on one core, fmu/direct <= 3.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from vga_fmu.cosim import load_scenario, run_scenario  # noqa: E402
from vga_fmu.cosim import backends, run as run_mod  # noqa: E402

OUTER = ("kinematics", "force", "angle")


class HighLevelFmu(backends.FmuComponent):
    """The fmu backend with fmpy's list-based calls (allocates ctypes arrays per call)."""

    def gs_step(self, t, h):
        buf = self.buf
        f = self.fmu
        vals = [buf[s] for s in self.in_src]
        if self.ni:
            f.setReal(list(self.ivr), vals)
        if self.n_get:
            buf[self.g0:self.g1] = f.getReal(list(self.gvr))
        f.doStep(t, h)

    def read_pre(self, t):
        self.buf[self.out0:self.out0 + self.n_pre] = self.fmu.getReal(list(self.ovr_pre))


def _time(scenario, backend, overrides, fmu_dir, repeat, component_cls=None):
    rtf, walls, steps = [], [], None
    orig = run_mod.make_component
    if component_cls is not None:
        def make(comp, b, path=None):
            return component_cls(comp.name, comp.model, comp.interface, comp.parameters, path)
        run_mod.make_component = make
    try:
        for _ in range(repeat):
            r = run_scenario(scenario, backend=backend, overrides=overrides, fmu_dir=fmu_dir)
            walls.append(r.summary["wall_time_run_s"])
            rtf.append(r.summary["real_time_factor"])
            steps = r.summary["step"], r.summary["step_multiples"]
            metric = r.metrics.get("rms_force_error")
    finally:
        run_mod.make_component = orig
    return {"rtf_best": max(rtf), "rtf_median": statistics.median(rtf), "wall_best_s": min(walls),
            "wall_median_s": statistics.median(walls), "base_step_s": steps[0],
            "component_steps_s": {n: m * steps[0] for n, m in steps[1].items()}, "rms_force_error": metric}


def _library_loop(stop, repeat):
    from vga_fmu.actuator import simulate

    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate(lambda t: 3433.5 + 200.0 * math.sin(2 * math.pi * 10.0 * t), lambda t: 0.0, stop, 1e-4)
        walls.append(time.perf_counter() - t0)
    return {"rtf_best": stop / min(walls), "rtf_median": stop / statistics.median(walls)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "fig11_force_tracking.yaml"))
    ap.add_argument("--fmu-dir", default=str(ROOT / "fmus"))
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cpu", type=int, default=None, help="core to pin to (default: the first allowed)")
    ap.add_argument("--json", default=None, help="also write the numbers to this file")
    args = ap.parse_args(argv)

    if hasattr(os, "sched_setaffinity"):
        cpu = args.cpu if args.cpu is not None else min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        where = f"pinned to core {cpu} of {os.cpu_count()}"
    else:  # pragma: no cover
        where = "not pinned (no sched_setaffinity)"
    sc = load_scenario(args.scenario)
    run_scenario(args.scenario, fmu_dir=args.fmu_dir)  # build stale FMUs, warm up imports
    configs = [("scenario", {}),
               ("outer x2", {f"{n}.step_multiple": 2 for n in OUTER}),
               ("single rate", {f"{n}.step_multiple": 1 for n in OUTER})]
    out = {"scenario": sc.name, "stop_time_s": sc.stop_time, "cpu": where, "repeat": args.repeat, "configs": {}}
    print(f"{sc.name}: {sc.stop_time:g} s simulated, {where}, best / median of {args.repeat} runs")
    print(f"{'configuration':24s} {'steps [s]':34s} {'fmu RTF':>15s} {'direct RTF':>15s} {'fmu/direct':>10s}"
          f" {'RMS err [N]':>11s}")
    for label, ov in configs:
        f = _time(args.scenario, "fmu", ov, args.fmu_dir, args.repeat)
        d = _time(args.scenario, "direct", ov, args.fmu_dir, args.repeat)
        ratio = f["wall_median_s"] / d["wall_median_s"]
        cs = f["component_steps_s"]
        steps = f"base {f['base_step_s']:g}; outer {cs['angle']:g}, inner {cs['current']:g}"
        print(f"{label:24s} {steps:34s} {f['rtf_best']:6.2f} / {f['rtf_median']:6.2f} "
              f"{d['rtf_best']:6.2f} / {d['rtf_median']:6.2f} {ratio:10.2f} {f['rms_force_error']:11.4f}")
        out["configs"][label] = {"fmu": f, "direct": d, "fmu_over_direct_wall": ratio}
    hl = _time(args.scenario, "fmu", {}, args.fmu_dir, args.repeat, HighLevelFmu)
    low = out["configs"]["scenario"]["fmu"]
    print(f"{'fmu, high-level calls':24s} {'as scenario':34s} {hl['rtf_best']:6.2f} / {hl['rtf_median']:6.2f}"
          f"   (low-level saves {100 * (1 - low['wall_median_s'] / hl['wall_median_s']):.0f} % of the wall time)")
    lib = _library_loop(sc.stop_time, args.repeat)
    print(f"{'library loop (no master)':24s} {'all 1e-4':34s} {'':15s} {lib['rtf_best']:6.2f} / "
          f"{lib['rtf_median']:6.2f}")
    out["configs"]["fmu high-level calls"] = hl
    out["library_loop"] = lib
    s = out["configs"]["scenario"]
    ok_rtf, ok_ratio = s["fmu"]["rtf_median"] >= 2.0, s["fmu_over_direct_wall"] <= 3.0
    print(f"targets on the scenario as written: fmu RTF >= 2: {'met' if ok_rtf else 'MISSED'} "
          f"(median {s['fmu']['rtf_median']:.2f}); fmu/direct <= 3: {'met' if ok_ratio else 'MISSED'} "
          f"({s['fmu_over_direct_wall']:.2f})")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
