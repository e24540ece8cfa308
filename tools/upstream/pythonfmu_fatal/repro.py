#!/usr/bin/env python3
"""Reproducer: pythonfmu 0.7 crashes the process after a ``do_step`` that raised, if the instance is freed.

Builds a trivial pythonfmu FMU (no project code) whose ``do_step`` raises from t = 0.05 s, and
runs it in fmpy: instantiate, initialise, step until fmi2DoStep returns fmi2Fatal, then
(``--free``) fmi2FreeInstance, and instantiate again, ``--instances`` times. It prints the
reference count of the FMU class after each stage::

    python tools/upstream/pythonfmu_fatal/repro.py --free      # SIGSEGV: at the 2nd instance or at exit
    python tools/upstream/pythonfmu_fatal/repro.py             # no fmi2FreeInstance after the fatal: runs

pythonfmu 0.7 releases the instance's Python objects (``pClass_``, ``pInstance_``, ``pMessages_``)
when it reports the exception (PySlaveInstance.cpp, ``handle_py_exception`` calls ``cleanPyObject``,
which does not null the pointers) and again in the destructor that fmi2FreeInstance runs: the class
loses a reference per freed failed instance and the heap is corrupted. ``vga-fmu check`` therefore
makes no call to an FMU after it returned fmi2Fatal (the FMI rule) and runs the later checks in a
fresh process (vga_fmu/contract/host.py, cli.py).
"""

import argparse
import os
import subprocess
import sys
import tempfile

SCRIPT = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Raiser(Fmi2Slave):
    """A trivial FMU whose do_step raises from t = 0.05 s."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = 0.0
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= 0.05:
            raise RuntimeError("do_step raises")
        self.y = current_time
        return True
'''


def build(folder: str) -> str:
    """Build the trivial FMU into ``folder`` with ``pythonfmu build``: the FMU's path."""
    src = os.path.join(folder, "raiser.py")
    with open(src, "w") as f:
        f.write(SCRIPT)
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", src, "-d", folder], check=True,
                   capture_output=True)
    return os.path.join(folder, "Raiser.fmu")


def run(fmu: str, instances: int, free: bool) -> None:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu)
    unzipped = extract(fmu)
    for k in range(instances):
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=f"i{k}")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        cls = sys.modules["raiser"].Raiser
        print(f"instance {k}: class references {sys.getrefcount(cls)}", flush=True)
        t = 0.0
        try:
            while t < 0.1:
                s.doStep(t, 0.01)
                t += 0.01
        except Exception as e:  # fmpy's FMICallException
            print(f"instance {k}: {e} at t = {t:.2f} s; class references {sys.getrefcount(cls)}", flush=True)
        if free:
            s.freeInstance()
            print(f"instance {k}: freed; class references {sys.getrefcount(cls)}", flush=True)
    print("all instances ran", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--free", action="store_true", help="call fmi2FreeInstance after the fatal doStep")
    ap.add_argument("--instances", type=int, default=3)
    ap.add_argument("--fmu", help="an FMU built from SCRIPT (default: build one in a temporary folder)")
    a = ap.parse_args()
    if a.fmu:
        run(a.fmu, a.instances, a.free)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build(tmp)
        p = subprocess.run([sys.executable, __file__, "--fmu", fmu, "--instances", str(a.instances)]
                           + (["--free"] if a.free else []))
        print(f"exit status {p.returncode}" + (" (SIGSEGV)" if p.returncode == -11 else ""))
        return 0


if __name__ == "__main__":
    sys.exit(main())
