#!/usr/bin/env python3
"""Where the VGA car's step goes in process: each slave class's step against its model's own work.

    python benchmarks/bench_full_car_parts.py [--steps 5000] [--repeat 3]

For each slave class of the wiring ``full_car`` (VgaActuator, FullCar,
FullCarController), in this process, pinned to one core, CPU time of the
thread (``time.thread_time``), best of --repeat:

* ``step``: one 1 ms step as the master's Gauss-Seidel loop drives the class
  (FullCar: get the outputs without feedthrough, set the inputs, get the
  others, do_step; FullCarController: set, get the four references, do_step;
  VgaActuator: set, get F_act and E_elec, do_step), the inputs smooth sines;
* ``model``: the library calls that step makes, made directly on the model
  (VgaActuator: the outputs with feedthrough at the new inputs and at the end
  of the step, the coupled step, the energy terms, the state kept; FullCar:
  its outputs with feedthrough twice, those of the state, the coupled step and
  the state; FullCarController: the law twice, its advance and the state);
* ``glue``: the difference, the slave layer's Python (input checks, the
  outputs' bookkeeping and finiteness checks, the FMU state kept for a
  refused step).

No FMI layer here (the fmu backend adds it: ``bench_full_car.py``, fmu minus
direct backend). The per-class numbers are for one instance; the car has four
VgaActuators.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))

from vga_fmu import compiled  # noqa: E402
from vga_fmu.fmi.models.full_car_controller_fmu import FullCarController  # noqa: E402
from vga_fmu.fmi.models.full_car_fmu import FullCar  # noqa: E402
from vga_fmu.fmi.models.vga_actuator_fmu import VgaActuator  # noqa: E402
from vga_fmu.parameters import default  # noqa: E402

H = 1e-3
F0 = default("m_l") * default("g")
clock = time.thread_time


def _slave(cls):
    sl = cls(instance_name="bench", resources=None)
    sl.setup_experiment(0.0, 10.0, None)
    sl.enter_initialization_mode()
    sl.exit_initialization_mode()
    return sl, {v.name: vr for vr, v in sl.vars.items()}


def _inputs(cls, n):
    """Input values per step, in INPUTS order: smooth sines within the ranges."""
    names = [name for name, _, _ in cls.INPUTS]
    out = []
    for k in range(n):
        row = []
        for j, name in enumerate(names):
            s = math.sin(2 * math.pi * (1.0 + 0.7 * j) * k * H + j)
            if name.startswith("F_"):
                row.append(F0 + 200.0 * s)
            elif name == "alpha":
                row.append(0.05 * s)
            else:
                row.append(0.01 * s)
        out.append(row)
    return out


def step_cost(cls, n):
    sl, vr = _slave(cls)
    vin = [vr[name] for name, _, _ in cls.INPUTS]
    pre = [vr[o] for o, deps in cls.OUTPUTS if not deps] if cls is FullCar else []
    if cls is VgaActuator:  # what the master reads of it in the wiring full_car (F_act to the car, E_elec recorded)
        post = [vr["F_act"], vr["E_elec"]]
    else:
        post = [vr[o] for o, deps in cls.OUTPUTS if deps or cls is not FullCar]
    ins = _inputs(cls, n)
    t0 = clock()
    for k in range(n):
        if pre:
            sl.get_real(pre)
        sl.set_real(vin, ins[k])
        sl.get_real(post)
        sl.do_step(k * H, H)
    return (clock() - t0) / n


def model_cost(cls, n):
    sl, _ = _slave(cls)
    ins = _inputs(cls, n)
    m = sl.model
    t0 = clock()
    if cls is VgaActuator:
        act = m.model
        for k in range(n):
            F, a = ins[k]
            y = act.outputs(F, a)
            act.saturation(F, a, y[2], False)
            act.spring_energy(a)
            m.step(ins[k], H)
            F, a = m.inputs.at_end()
            y = act.outputs(F, a)
            act.saturation(F, a, y[2], False)
            act.spring_energy(a)
            act.energy_terms()
            m.get_state()
    elif cls is FullCar:
        car = m.model
        for k in range(n):
            u = ins[k]
            car.direct_outputs(u[0:4], u[4:8], m.inputs.slopes(u)[4:8], u[8], u[9])
            m.step(u, H)
            u = m.inputs.at_end()
            car.direct_outputs(u[0:4], u[4:8], m.inputs.slopes(u)[4:8], u[8], u[9])
            car.state_outputs()
            m.get_state()
    else:
        for k in range(n):  # the inputs in INPUTS order, as FullCarController._args groups them
            v = ins[k]
            a = (v[0], v[1], v[2], tuple(v[3:7]), v[7], v[8], tuple(v[9:13]), tuple(v[13:16]), tuple(v[16:20]))
            m.F_ref(*a)
            m.advance(*a[:6], H, *a[6:])
            m.F_ref(*a)
            m.get_state()
    return (clock() - t0) / n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cpu", type=int, default=None)
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {args.cpu if args.cpu is not None else min(os.sched_getaffinity(0))})
    st = compiled.status()
    print(f"per-step code: {st['path']} ({st['reason']}); one instance, CPU us per 1 ms step, "
          f"best of {args.repeat} x {args.steps} steps")
    for cls in (VgaActuator, FullCar, FullCarController):
        step = min(step_cost(cls, args.steps) for _ in range(args.repeat))
        model = min(model_cost(cls, args.steps) for _ in range(args.repeat))
        print(f"  {cls.__name__:18s} step {1e6 * step:6.1f}   model {1e6 * model:6.1f}   "
              f"glue {1e6 * (step - model):6.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
