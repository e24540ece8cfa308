"""Fault campaign over every FMU (issue 9, items 1-5), as a hostile or careless host would try it.

For every FMU of ``vga_fmu.fmi.models.FMU_MODULES``, through fmpy (tests/fmuhost.py): every input
set to NaN, +-inf, +-1e300 and beyond its declared range; every Real parameter set to NaN, +-inf,
+-1e300 and just beyond each end of its declared range (step parameters also to 1e-12) as a start
value, and the tunable ones also mid-run;
communication steps of 1e-300 s and 1e300 s (and 0, negative, NaN); a foreign and a garbage FMU
state. Each case starts from a freshly initialised instance (fmi2Reset), takes a few good steps,
applies the fault, reads the outputs and steps, then restores a valid value and steps again.

Each FMU's cases run in a worker process of their own, case by case under a time limit, so that
a hang is killed and counted (and the campaign goes on with the next case), and a crash of the
host process is counted rather than taking the test run down. Asserted: no output is ever
non-finite while the FMU reports OK; no hang; no crash; every non-finite or out-of-range input
and every parameter outside its declared range (every parameter has one), every too small step
parameter and every absurd step (1e300 s) is refused clearly (an error-level log naming the variable,
and the step refused or the write ignored); the instance works again once valid values are back.
The counts are printed: tried; clear (refused or ignored with an error naming the variable, the
step or the state); other (refused for a consequence: a non-finite state or output, or a
warning); silent (accepted without a word, all outputs finite: e.g. 1e300 as a gain); bad
(a non-finite output with status OK); crash; hang; not recovered.

Run alone: ``python -m pytest -q -s -n 0 tests/test_campaign_fmus.py`` (``-n 0``: in this process,
where ``-s`` shows the counts).
"""

from __future__ import annotations

import json
import math
import os
import select
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASE_TIMEOUT = 20.0  # s for one case (a case takes some milliseconds): beyond it, a hang
WORKERS = 2
BAD_VALUES = (math.nan, math.inf, -math.inf, 1e300, -1e300)
BAD_STEPS = (1e-300, 1e300, 0.0, -1e-3, math.nan, math.inf)
GOOD_STEPS, AFTER_STEPS = 3, 3


def cases(md) -> list[tuple]:
    """Every case for the FMU of model description ``md``, in a fixed order: (kind, name, value)."""
    out = []
    for v in md.modelVariables:
        if v.causality == "input":
            beyond = ()
            if v.min is not None and v.max is not None:  # (every input has a range: test_fmus.py)
                lo, hi = float(v.min), float(v.max)
                beyond = (hi + (hi - lo), lo - (hi - lo))
            for x in BAD_VALUES + beyond:
                out.append(("input", v.name, x))
    for v in md.modelVariables:
        if v.causality == "parameter" and v.type == "Real":
            extra = (1e-12,) if v.name.startswith("dt_") else ()  # the internal step parameters
            if v.min is not None and v.max is not None:  # just beyond each end of its declared range
                lo, hi = float(v.min), float(v.max)
                extra += (hi + max(hi - lo, 1.0), lo - max(hi - lo, 1.0))
            for x in BAD_VALUES + extra:
                out.append(("param_init", v.name, x))
            if v.variability == "tunable":
                for x in BAD_VALUES + extra:
                    out.append(("param_run", v.name, x))
    for h in BAD_STEPS:
        out.append(("step", "", h))
    out.append(("state", "foreign", 0.0))
    out.append(("state", "garbage", 0.0))
    return out


def _must_refuse(kind, name, value, limits=None) -> bool:
    """Cases that must be refused clearly: non-finite or out-of-range inputs, non-finite parameters and
    parameters outside their declared range ``limits`` (every parameter has one), step parameters below
    their bound, non-positive, non-finite or absurdly long (1e300 s) steps, foreign states."""
    if kind == "input" or kind == "state":
        return True
    if kind in ("param_init", "param_run"):
        return not math.isfinite(value) or value == 1e-12 or (limits is not None and
                                                              not limits[0] <= value <= limits[1])
    if kind == "step":
        return not (value > 0 and math.isfinite(value)) or value >= 1e300
    return False


# ---------------------------------------------------------------------------------------------
# worker: runs the cases of one FMU in this process, prints one JSON line per case

def _worker(path: str, name: str, first: int, foreign_path: str) -> None:
    sys.path.insert(0, str(HERE))
    from fmpy.fmi1 import FMICallException
    from fmuhost import FmuInstance

    logs: list = []
    inst = FmuInstance(path, name, logs)
    md = inst.md
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    ins = [v for v in md.modelVariables if v.causality == "input"]
    h = md.defaultExperiment.stepSize if md.defaultExperiment and md.defaultExperiment.stepSize else 1e-3
    h = float(h)
    foreign = FmuInstance(foreign_path, "foreign", [])
    foreign_blob = foreign.fmu.serializeFMUstate(foreign.fmu.getFMUstate())
    foreign.free()

    def reinit(**start):
        inst.fmu.reset()
        inst.fmu.setupExperiment(startTime=0.0)
        inst.fmu.enterInitializationMode()
        for k, v in start.items():
            inst.set(k, v)
        inst.fmu.exitInitializationMode()

    def good_input(v, k):
        start = float(v.start)
        x = start + 0.05 * max(1.0, abs(start)) * math.sin(0.1 * k + 1)
        return max(min(x, float(v.max)), float(v.min)) if v.max is not None else x

    def drive(k):
        if ins:
            inst.set_many([v.name for v in ins], [good_input(v, k) for v in ins])

    class Rec:
        def __init__(self):
            self.bad = []  # non-finite outputs returned with OK
            self.refused = False  # some call returned non-OK
            self.step_ok_with_fault = False

        def read(self, where):
            try:
                ys = inst.get(outs)
            except FMICallException:
                self.refused = True
                return None
            nonfinite = [n for n, y in zip(outs, ys) if not math.isfinite(y)]
            if nonfinite:
                self.bad.append(f"{where}: {nonfinite}")
            return ys

        def step(self, t, dt):
            try:
                inst.fmu.doStep(t, dt)
                return True
            except FMICallException:
                self.refused = True
                return False

    for idx, (kind, vname, value) in enumerate(cases(md)):
        if idx < first:
            continue
        print(json.dumps({"start": idx}), flush=True)
        t0 = time.perf_counter()
        r = Rec()
        fatal = False
        try:
            start = {vname: value} if kind == "param_init" else {}
            reinit(**start)
            del logs[:]
            t = 0.0
            for k in range(GOOD_STEPS):
                if kind != "param_init":
                    drive(k)
                r.read("before")
                r.step(t, h)
                t += h
            if kind != "param_init":
                del logs[:]
            if kind in ("input", "param_run"):
                inst.set(vname, value)
                r.read("after the write")
                if r.step(t, h):
                    t += h
                    r.step_ok_with_fault = True
                r.read("after the step")
                if kind == "param_run":
                    written_back = inst.get([vname])[0]
                    ignored = not (written_back == value or (math.isnan(value) and math.isnan(written_back)))
                else:
                    ignored = False
            elif kind == "param_init":
                ignored = False
                r.read("after initialization")
                if r.step(t, h):
                    t += h
                    r.step_ok_with_fault = True
                r.read("after the step")
            elif kind == "step":
                ignored = False
                if r.step(t, value):
                    r.step_ok_with_fault = True
                    t += value if math.isfinite(value) else 0.0
                r.read("after the step")
            else:  # state
                ignored = False
                blob = foreign_blob if vname == "foreign" else b"\x00 not a state \xff"
                try:
                    s = inst.fmu.deSerializeFMUstate(blob)
                    inst.fmu.setFMUstate(s)
                except FMICallException as e:
                    r.refused = True
                    fatal = "fatal" in str(e)
                r.read("after setFMUstate")
                if not fatal and r.step(t, h):
                    t += h
                    r.step_ok_with_fault = True
                r.read("after the step")
            errors = [m for st, m in logs if st >= 3]
            if kind == "step":
                named = any("step" in m for m in errors)
            elif kind == "state":
                named = any("FMUstate" in m for m in errors)
            else:
                named = any(vname in m for m in errors)
            clear = named and (not r.step_ok_with_fault or ignored or (kind == "param_init" and r.refused))
            # recovery: valid values back (a fixed parameter needs a reset), then steps work
            recovered = True
            if not fatal:
                if kind == "param_init" or (kind == "param_run" and not ignored and
                                            next(v for v in md.modelVariables if v.name == vname).variability
                                            != "tunable"):
                    reinit()
                    t = 0.0
                elif kind == "param_run":
                    inst.set(vname, float(next(v for v in md.modelVariables if v.name == vname).start))
                elif kind == "input":
                    drive(GOOD_STEPS)
                elif kind == "state":
                    pass
                for k in range(AFTER_STEPS):
                    if kind != "param_init":
                        drive(GOOD_STEPS)  # the valid input restored, held
                    ok = r.step(t, h)
                    t += h
                    recovered = recovered and ok
                ys = r.read("after recovery")
                recovered = recovered and ys is not None and all(math.isfinite(y) for y in ys)
            result = dict(case=idx, clear=bool(clear), silent=bool(r.step_ok_with_fault and not errors),
                          bad=r.bad, refused=r.refused, recovered=bool(recovered and not fatal), fatal=fatal,
                          errors=errors[:2], seconds=time.perf_counter() - t0)
        except Exception as e:  # an exception of the host side: a failure of this case
            result = dict(case=idx, exception=f"{type(e).__name__}: {e}", clear=False, silent=False, bad=[],
                          refused=False, recovered=False, fatal=False, errors=[], seconds=time.perf_counter() - t0)
        print(json.dumps(result), flush=True)
        if fatal:  # the instance is gone: a fresh worker for the rest
            break
    # end without freeing the instance or finalizing the interpreter: what is tested here is the FMU
    # calls; the interpreter shutdown with pythonfmu instances alive is a matter of its own (it aborts
    # now and then in pythonfmu 0.7)
    sys.stdout.flush()
    os._exit(0)


# ---------------------------------------------------------------------------------------------
# parent: one worker per FMU, restarted after a hang or a crash

def _run_fmu(path: Path, name: str, foreign: Path, n_cases: int) -> dict:
    results: dict[int, dict] = {}
    first = 0
    while first < n_cases:
        proc = subprocess.Popen([sys.executable, __file__, "worker", str(path), name, str(first), str(foreign)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1,
                                cwd=str(HERE.parent))
        current, buf = None, ""
        deadline = time.monotonic() + 60.0  # start-up (first import, instantiation)
        while True:
            timeout = deadline - time.monotonic()
            ready = select.select([proc.stdout], [], [], max(timeout, 0.0))[0] if timeout > 0 else []
            if not ready:  # hang
                proc.kill()
                proc.wait()
                if current is None:
                    raise AssertionError(f"{name}: the worker did not start within 60 s")
                results[current] = dict(case=current, hang=True)
                first = current + 1
                break
            line = proc.stdout.readline()
            if not line:  # the worker ended
                rc = proc.wait()
                err = proc.stderr.read()
                if current is not None and current not in results:
                    results[current] = dict(case=current, crash=rc, stderr=err[-500:])
                    first = current + 1
                elif rc != 0:
                    raise AssertionError(f"{name}: the worker failed outside a case (rc {rc}): {err[-2000:]}")
                else:
                    first = max(results) + 1 if results else n_cases
                break
            msg = json.loads(line)
            if "start" in msg:
                current = msg["start"]
                deadline = time.monotonic() + CASE_TIMEOUT
            else:
                results[msg["case"]] = msg
                if msg.get("fatal"):
                    pass  # the worker returns; restarted at the next case
        proc.stdout.close()
        proc.stderr.close()
    return results


def test_fault_campaign_over_every_fmu(fmu_paths):
    from fmpy import read_model_description

    from vga_fmu.fmi.models import FMU_MODULES

    t0 = time.perf_counter()
    plan, limits = {}, {}
    for name in FMU_MODULES:
        md = read_model_description(str(fmu_paths[name]))
        plan[name] = cases(md)
        limits[name] = {v.name: (float(v.min), float(v.max)) for v in md.modelVariables
                        if v.causality == "parameter" and v.min is not None and v.max is not None}
    foreign_of = {name: fmu_paths["VgaDrive" if name != "VgaDrive" else "VgaActuator"] for name in FMU_MODULES}
    with ThreadPoolExecutor(WORKERS) as pool:
        futures = {name: pool.submit(_run_fmu, fmu_paths[name], name, foreign_of[name], len(plan[name]))
                   for name in FMU_MODULES}
        results = {name: f.result() for name, f in futures.items()}
    counts = dict(tried=0, clear=0, other=0, silent=0, bad=0, crash=0, hang=0, not_recovered=0)
    failures = []
    print()
    for name in FMU_MODULES:
        c = dict.fromkeys(counts, 0)
        for idx, case in enumerate(plan[name]):
            res = results[name].get(idx, dict(case=idx, missing=True))
            label = f"{name} {case[0]} {case[1]}={case[2]!r}"
            c["tried"] += 1
            if res.get("hang"):
                c["hang"] += 1
                failures.append(f"{label}: hang (over {CASE_TIMEOUT} s)")
                continue
            if "crash" in res or res.get("missing"):
                c["crash"] += 1
                failures.append(f"{label}: host crash {res}")
                continue
            if "exception" in res:
                c["crash"] += 1
                failures.append(f"{label}: host exception {res['exception']}")
                continue
            if res["bad"]:
                c["bad"] += 1
                failures.append(f"{label}: non-finite output with status OK: {res['bad']}")
            if res["clear"]:
                c["clear"] += 1
            elif res["silent"]:
                c["silent"] += 1
            else:  # refused for a consequence (non-finite state or outputs), or logged and accepted
                c["other"] += 1
            if res.get("fatal"):
                failures.append(f"{label}: fmi2Fatal")
            if _must_refuse(*case, limits[name].get(case[1])) and not res["clear"]:
                failures.append(f"{label}: not refused clearly (errors logged: {res['errors']})")
            if not res["recovered"]:
                c["not_recovered"] += 1
                failures.append(f"{label}: the instance did not work again with valid values")
        print(f"  {name:22s} " + "  ".join(f"{k} {v}" for k, v in c.items()))
        for k in counts:
            counts[k] += c[k]
    elapsed = time.perf_counter() - t0
    print(f"  {'all FMUs':22s} " + "  ".join(f"{k} {v}" for k, v in counts.items()) + f"  ({elapsed:.1f} s)")
    assert not failures, f"{len(failures)} failures:\n" + "\n".join(failures[:40])
    assert counts["bad"] == counts["crash"] == counts["hang"] == 0


if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "worker":
    _worker(sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5])
