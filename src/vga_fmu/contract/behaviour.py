"""The behavioural checks of the contracts: what an FMU must do, each with its bound and its reason.

Every check is one small function ``check(fmu, contract) -> list[CheckResult]``
registered in :data:`CHECKS` with the bound it holds and why; a contract lists
the checks that apply to it (``behaviour`` in its data, chosen by
:func:`vga_fmu.contract.checks_for` when the contract is generated). The FMU is driven through
fmpy's ``FMU2Slave`` only (:mod:`vga_fmu.contract.host`), so a foreign
implementation is checked by what it does.

The drive signal of an FMU (:func:`drive_signal`): an actuator (input F_ref,
output F_act) gets the paper's Fig. 11 reference, 200 N at 10 Hz around its
start value; any other FMU each input at its start value plus a 5 Hz sine of
0.2 % of its declared range.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

from ..checks import CheckResult, format_value
from . import checks_for  # noqa: F401 - chosen with the contract's data; importable from here too
from .interface import same_number
from .host import DISCARD, ERROR, FATAL, OK, WARNING, Instance, run, status_name

#: length of the generic runs [s] and number of steps before a state is saved
T_RUN = 0.2
N_SAVE = 50


@dataclass(frozen=True)
class Check:
    """A behavioural check: the function, its bound (as text) and the reason for the bound."""

    name: str
    function: Callable
    bound: str
    reason: str


CHECKS: dict[str, Check] = {}


def check(name: str, bound: str, reason: str):
    """Register the decorated function as behavioural check ``name``."""
    def deco(fn):
        CHECKS[name] = Check(name, fn, bound, reason)
        return fn
    return deco


# --- the drive signal and the runs ------------------------------------------------------------

def _names(contract, causality):
    return [v["name"] for v in contract["variables"] if v["causality"] == causality]


def step_of(contract) -> float:
    """The communication step the checks run at: the validated one, else the default."""
    return contract["validated_step"] or contract["default_step"]


def drive_signal(fmu, contract, scale: float = 1.0, phase: float = 0.0):
    """``signal(t)`` -> input values (contract order) around the FMU's own start values."""
    inputs = [v for v in contract["variables"] if v["causality"] == "input"]
    base = [fmu.start(v["name"]) if fmu.start(v["name"]) is not None else (v["start"] or 0.0) for v in inputs]
    amp, freq = [], []
    for v in inputs:
        if v["name"] == "F_ref" and "F_act" in fmu.var:
            amp.append(200.0)  # Fig. 11: 200 N at 10 Hz
            freq.append(10.0)
        elif "alpha" in fmu.var and "F_act" in fmu.var and v["name"] == "alpha":
            amp.append(0.0)  # Fig. 11: alpha = 0
            freq.append(0.0)
        else:
            span = (v["max"] - v["min"]) if v["min"] is not None else 2.0 * (abs(v["start"] or 0.0) + 1.0)
            amp.append(0.002 * span)
            freq.append(5.0)
    w = [2.0 * math.pi * f for f in freq]

    def signal(t):
        return [b + scale * a * math.sin(wi * t + phase) for b, a, wi in zip(base, amp, w)]
    return signal


def _setup(fmu, contract):
    """The step, the input and output names and the drive signal of a check's run."""
    return step_of(contract), _names(contract, "input"), _names(contract, "output"), drive_signal(fmu, contract)


def _run(fmu, contract, n=None, inst=None, scale=1.0, phase=0.0, **start):
    h = step_of(contract)
    n = n if n is not None else int(round(T_RUN / h))
    own = inst is None
    inst = inst or Instance(fmu, **start)
    try:
        return run(inst, _names(contract, "input"), _names(contract, "output"),
                   drive_signal(fmu, contract, scale, phase), n, h)
    finally:
        if own:
            inst.free()


def _first_difference(outputs, a_rows, b_rows, a_times):
    """``(max |a - b|, text naming the first differing output and time)`` of two runs."""
    worst, first = 0.0, None
    for t, ra, rb in zip(a_times, a_rows, b_rows):
        for name, x, y in zip(outputs, ra, rb):
            if x != y and not (math.isnan(x) and math.isnan(y)):
                d = abs(x - y) if math.isfinite(x) and math.isfinite(y) else math.inf
                worst = max(worst, d)
                if first is None:
                    first = f"{name} differs at t = {t:.6g} s: {x!r} against {y!r}"
    if len(a_rows) != len(b_rows):
        first = first or f"the runs have {len(a_rows)} and {len(b_rows)} points"
        worst = math.inf
    return worst, first


def _result(name, ok, value="", message="", **kw):
    c = CHECKS[name]
    return CheckResult(f"behaviour.{name}", "pass" if ok else "fail", value, c.bound,
                       message if message or not ok else c.reason, **kw)


# --- the checks -------------------------------------------------------------------------------

@check("static_hold", "<= 1e-06 N",
       "start_at_equilibrium starts at rest in the equilibrium that holds the start F_ref: F_act = F_ref "
       "from the first point on, to rounding")
def static_hold(fmu, contract):
    h = step_of(contract)
    out = []
    starts = [{}]
    if "alpha" in fmu.var and fmu.var["alpha"].max is not None:  # and off the design position
        starts.append({"alpha": 0.2, "F_ref": 3000.0})
    worst, where = 0.0, ""
    for start in starts:
        with Instance(fmu, **start) as inst:
            F_ref = start.get("F_ref", fmu.start("F_ref"))
            ins = _names(contract, "input")
            values = [start.get(n, fmu.start(n)) for n in ins]
            times, rows, problem = run(inst, ins, ["F_act"], lambda t: values, int(round(0.1 / h)), h)
        if problem:
            return [_result("static_hold", False, message=f"{problem} (start {start or 'default'})")]
        for t, (F,) in zip(times, rows):
            if abs(F - F_ref) > worst:
                worst, where = abs(F - F_ref), f"F_act = {F!r} N, F_ref = {F_ref} N at t = {t:.6g} s " \
                                               f"(start {start or 'default'})"
    ok = worst <= 1e-6
    out.append(_result("static_hold", ok, format_value(worst, "N"), "" if ok else
                       f"F_act does not hold F_ref at start_at_equilibrium: {where}"))
    return out


#: the bounds of fig11_tracking: RMS of F_act - F_ref after the first period, and of F_act against
#: the package's fine reference (the five-FMU cascade at 1e-4 s) over the whole run
FIG11_TRACKING_RMS = 10.0
FIG11_REFERENCE_RMS = 2.0


@check("fig11_tracking", f"<= {FIG11_TRACKING_RMS:g} N RMS (F_act - F_ref, t >= 0.1 s); "
                         f"<= {FIG11_REFERENCE_RMS:g} N RMS against the 1e-4 s reference",
       "the paper's Fig. 11 case (200 N at 10 Hz, alpha = 0) tracks to 8.1 N RMS after the first period "
       "(docs/paper-comparison.md); 10 N is 5 % of the amplitude")
def fig11_tracking(fmu, contract):
    from ..actuator import simulate

    h = step_of(contract)
    times, rows, problem = _run(fmu, contract)
    if problem:
        return [_result("fig11_tracking", False, message=problem)]
    signal = drive_signal(fmu, contract)
    i_F = _names(contract, "input").index("F_ref")
    k_F = _names(contract, "output").index("F_act")
    e = [r[k_F] - signal(t)[i_F] for t, r in zip(times, rows) if t >= 0.1 - 1e-12]
    rms = math.sqrt(sum(x * x for x in e) / len(e))
    ok = rms <= FIG11_TRACKING_RMS
    res = [CheckResult("behaviour.fig11_tracking", "pass" if ok else "fail", format_value(rms, "N"),
                       f"<= {FIG11_TRACKING_RMS:g} N", CHECKS["fig11_tracking"].reason if ok else
                       f"F_act misses F_ref by {rms:.4g} N RMS over t >= 0.1 s")]
    changed = [v["name"] for v in contract["variables"] if v["causality"] == "parameter"
               and fmu.start(v["name"]) is not None and not same_number(fmu.start(v["name"]), v["start"])]
    if changed:
        res.append(CheckResult("behaviour.fig11_reference", "skip", message="re-parameterised ("
                               + ", ".join(changed) + "): the reference is for the default parameters"))
        return res
    sub = int(round(h / 1e-4))
    ref = simulate(lambda t: signal(t)[i_F], lambda t: 0.0, times[-1] + 1e-4 / 2, h=1e-4)
    d = [r[k_F] - ref["F_act"][sub * k] for k, r in enumerate(rows) if sub * k < len(ref["F_act"])]
    rms_ref = math.sqrt(sum(x * x for x in d) / len(d))
    ok = rms_ref <= FIG11_REFERENCE_RMS
    res.append(CheckResult("behaviour.fig11_reference", "pass" if ok else "fail", format_value(rms_ref, "N"),
                           f"<= {FIG11_REFERENCE_RMS:g} N",
                           "coupled at the validated 1 ms the FMU is within 2 N RMS of the fine five-FMU answer "
                           "(0.22 N measured, docs/vehicle-integration.md)" if ok else
                           f"F_act is {rms_ref:.4g} N RMS from the fine five-FMU reference"))
    return res


@check("finite_outputs", "every output finite at every point; no refused step",
       "outputs are never NaN or infinite: a bad value is an error status with a logged reason")
def finite_outputs(fmu, contract):
    times, rows, problem = _run(fmu, contract)
    return [_result("finite_outputs", problem is None, f"{len(times)} points",
                    "" if problem is None else problem)]


@check("energy_balance", "|sum P_elec*H - E_elec| <= 1e-9 * max(1 J, |E_elec|)",
       "P_elec is the mean electrical power over the last communication step: its samples times the steps "
       "add up to E_elec, to rounding")
def energy_balance(fmu, contract):
    h = step_of(contract)
    outs = _names(contract, "output")
    times, rows, problem = _run(fmu, contract)
    if problem:
        return [_result("energy_balance", False, message=problem)]
    iP, iE = outs.index("P_elec"), outs.index("E_elec")
    total = sum(r[iP] * h for r in rows[1:])
    E = rows[-1][iE] - rows[0][iE]
    err = abs(total - E)
    tol = 1e-9 * max(1.0, abs(E))
    return [_result("energy_balance", err <= tol, format_value(err, "J"), "" if err <= tol else
                    f"sum of P_elec*H = {total:.9g} J but E_elec rose by {E:.9g} J")]


@check("step_warning", "exactly 1 logStatusWarning for 3 steps of 2x validated_step; 0 at validated_step",
       "beyond the validated step the results may be inaccurate: the FMU says so once per instance")
def step_warning(fmu, contract):
    H = contract["validated_step"]
    counts = {}
    for h in (H, 2.0 * H):
        with Instance(fmu) as inst:
            for k in range(3):
                inst.step(k * h, h)
            counts[h] = len(inst.warnings())
    ok = counts[H] == 0 and counts[2.0 * H] == 1
    value = f"{counts[H]} at {H:g} s, {counts[2.0 * H]} at {2.0 * H:g} s"
    msg = "" if ok else (f"validated_step {H:g} s: expected one warning for steps of {2.0 * H:g} s, got "
                         f"{counts[2.0 * H]}; and none at {H:g} s, got {counts[H]}")
    return [_result("step_warning", ok, value, msg)]


@check("input_range", "fmi2Discard (or fmi2Error) for a value outside [min, max] or NaN; then the same run "
                      "as without it",
       "an out-of-range or non-finite input is refused with a logged reason, the state left as it was")
def input_range(fmu, contract):
    h, ins, outs, signal = _setup(fmu, contract)
    res = []
    with Instance(fmu) as ref_inst:
        _, ref_rows, problem = run(ref_inst, ins, outs, signal, 6, h)
    if problem:
        return [_result("input_range", False, message=f"the run with valid inputs failed: {problem}")]
    for v in contract["variables"]:
        if v["causality"] != "input" or v["min"] is None:
            continue
        name, j = v["name"], ins.index(v["name"])
        bad_values = (v["max"] + 0.1 * (v["max"] - v["min"]), float("nan"))
        problems, statuses = [], []
        for bad in bad_values:
            with Instance(fmu) as inst:
                _, rows, problem = run(inst, ins, outs, signal, 3, h)
                if problem:
                    problems.append(f"before the bad value: {problem}")
                    continue
                values = signal(3 * h)
                values[j] = bad
                inst.set_inputs(ins, values)
                status = inst.step(3 * h, h)
                statuses.append(status)
                if status not in (DISCARD, ERROR):
                    problems.append(f"{name} = {bad} gave {status_name(status, fmu.fmi)} (expected "
                                    f"{status_name(DISCARD, fmu.fmi)} or {status_name(ERROR, fmu.fmi)})")
                    continue
                if not any(st >= ERROR for st, _c, _m in inst.logs):
                    problems.append(f"{name} = {bad} was refused without a logged reason")
                held = inst.get(outs)
                if not all(math.isfinite(x) for x in held):
                    problems.append(f"{name} = {bad}: outputs not finite after the refusal")
                _, rows2, problem = run(inst, ins, outs, signal, 3, h, t0=3 * h)
                if problem:
                    problems.append(f"{name} = {bad}: the run after the refusal failed: {problem}")
                    continue
                worst, first = _first_difference(outs, rows2, ref_rows[3:], [0.0] * 4)
                if first:
                    problems.append(f"{name} = {bad}: the refused step changed the state ({first})")
        ok = not problems
        res.append(CheckResult(f"behaviour.input_range.{name}", "pass" if ok else "fail",
                               ", ".join(status_name(st, fmu.fmi) for st in statuses),
                               CHECKS["input_range"].bound,
                               CHECKS["input_range"].reason if ok else "; ".join(problems)))
    return res


@check("state_restore", "bit for bit (max |difference| = 0)",
       "fmi2GetFMUstate / fmi2SetFMUstate and their serialized form resume exactly where the state was saved")
def state_restore(fmu, contract):
    h, ins, outs, signal = _setup(fmu, contract)
    n = int(round(T_RUN / h)) - N_SAVE
    with Instance(fmu) as inst:
        _, _, problem = run(inst, ins, outs, signal, N_SAVE, h)
        if problem:
            return [_result("state_restore", False, message=problem)]
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)
        times, a, pa = run(inst, ins, outs, signal, n, h, t0=N_SAVE * h)
        inst.fmu.setFMUstate(state)
        _, b, pb = run(inst, ins, outs, signal, n, h, t0=N_SAVE * h)
        state2 = inst.fmu.deSerializeFMUstate(blob)
        inst.fmu.setFMUstate(state2)
        _, c, pc = run(inst, ins, outs, signal, n, h, t0=N_SAVE * h)
        inst.fmu.freeFMUstate(state)
        inst.fmu.freeFMUstate(state2)
    problem = pa or pb or pc
    if problem:
        return [_result("state_restore", False, message=problem)]
    w1, f1 = _first_difference(outs, b, a, times)
    w2, f2 = _first_difference(outs, c, a, times)
    ok = not f1 and not f2
    msg = "" if ok else ("after fmi2SetFMUstate: " + f1 if f1 else "after fmi2DeSerializeFMUstate: " + f2)
    return [_result("state_restore", ok, format_value(max(w1, w2)), msg)]


@check("reset", "bit for bit (max |difference| = 0)",
       "after fmi2Reset and a new initialization the FMU runs as a fresh instance")
def reset(fmu, contract):
    h, ins, outs, signal = _setup(fmu, contract)
    n = int(round(0.1 / h))
    with Instance(fmu) as inst:
        times, a, pa = run(inst, ins, outs, signal, n, h)
        inst.fmu.reset()
        inst.initialize()
        _, b, pb = run(inst, ins, outs, signal, n, h)
    if pa or pb:
        return [_result("reset", False, message=pa or pb)]
    worst, first = _first_difference(outs, b, a, times)
    return [_result("reset", not first, format_value(worst), f"after fmi2Reset: {first}" if first else "")]


@check("two_instances", "bit for bit (max |difference| = 0)",
       "two instances in one process, stepped in turn with different inputs, run as each would alone: "
       "deterministic and independent")
def two_instances(fmu, contract):
    h = step_of(contract)
    ins, outs = _names(contract, "input"), _names(contract, "output")
    n = int(round(0.1 / h))
    sig_a, sig_b = drive_signal(fmu, contract), drive_signal(fmu, contract, scale=-1.5, phase=1.0)
    times, alone, p0 = _run(fmu, contract, n)
    a, b = Instance(fmu, "a"), Instance(fmu, "b")
    try:
        rows_a, rows_b, problem = [], [], p0
        for k in range(n + 1):
            t = k * h
            for inst, sig, rows in ((a, sig_a, rows_a), (b, sig_b, rows_b)):
                if k < n:  # as run(): the last point is read after the last step, inputs unchanged
                    inst.set_inputs(ins, sig(t))
                rows.append(inst.get(outs))
            if k < n:
                for inst in (a, b):
                    st = inst.step(t, h)
                    if st > WARNING and problem is None:
                        problem = f"fmi{fmu.fmi}DoStep at t = {t:.6g} s returned {status_name(st, fmu.fmi)}"
    finally:
        a.free()
        b.free()
    if problem:
        return [_result("two_instances", False, message=problem)]
    worst, first = _first_difference(outs, rows_a, alone, times)
    return [_result("two_instances", not first, format_value(worst),
                    f"instance a beside instance b: {first}" if first else "")]


#: per-step cost of the FMU (set the inputs, step, get the outputs) at most this many times that of a
#: trivial pythonfmu FMU of the same shape (same numbers of inputs and outputs, y = 2 u), both stepped
#: interleaved in the same process
STEP_COST_RATIO = 3.0

#: the trivial FMU (FMI 2.0 with pythonfmu, 3.0 with pythonfmu3): what any Python FMU of that shape costs
_TRIVIAL = {2: """
from pythonfmu import Fmi2Causality as C, Fmi2Slave, Real


class {cls}(Fmi2Slave):
    \"\"\"{n_in} inputs, {n_out} outputs, y_j = 2 u_(j mod {n_in}): the per-step floor of a Python FMU.\"\"\"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for i in range({n_in}):
            setattr(self, f"u{{i}}", 0.0)
            self.register_variable(Real(f"u{{i}}", causality=C.input))
        for j in range({n_out}):
            setattr(self, f"y{{j}}", 0.0)
            self.register_variable(Real(f"y{{j}}", causality=C.output))

    def do_step(self, t, h):
        for j in range({n_out}):
            setattr(self, f"y{{j}}", 2.0 * getattr(self, f"u{{j % {n_in}}}"))
        return True
""", 3: """
from pythonfmu3 import Fmi3Causality as C, Fmi3Slave, Fmi3Variability as V, Float64 as Real


class {cls}(Fmi3Slave):
    \"\"\"{n_in} inputs, {n_out} outputs, y_j = 2 u_(j mod {n_in}): the per-step floor of a Python FMU.\"\"\"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time = 0.0
        self.register_variable(Real("time", causality=C.independent, variability=V.continuous))
        for i in range({n_in}):
            setattr(self, f"u{{i}}", 0.0)
            self.register_variable(Real(f"u{{i}}", causality=C.input, variability=V.continuous, start=0.0))
        for j in range({n_out}):
            setattr(self, f"y{{j}}", 0.0)
            self.register_variable(Real(f"y{{j}}", causality=C.output, variability=V.continuous))

    def do_step(self, t, h):
        for j in range({n_out}):
            setattr(self, f"y{{j}}", 2.0 * getattr(self, f"u{{j % {n_in}}}"))
        return True
"""}
_trivial_fmus: dict = {}  # (fmi, n_in, n_out) -> FmuFile, built once per process


def trivial_fmu(fmi: int, n_in: int, n_out: int):
    """The trivial pythonfmu FMU of this shape (opened for driving as the checks drive any FMU)."""
    key = (fmi, n_in, n_out)
    if key not in _trivial_fmus:
        import atexit
        import shutil
        import tempfile
        from pathlib import Path

        from .host import FmuFile

        builder = "pythonfmu" if fmi == 2 else "pythonfmu3"
        from ..fmi.build import installed_builder  # never an FMU's bundled copy of pythonfmu

        tmp = Path(tempfile.mkdtemp(prefix="vgafmu_trivial_"))
        atexit.register(shutil.rmtree, tmp, True)
        cls = f"Trivial{fmi}x{n_in}x{n_out}"  # a module name of its own (one interpreter, one sys.modules)
        script = tmp / f"_vga_fmu_{cls.lower()}.py"
        script.write_text(_TRIVIAL[fmi].format(cls=cls, n_in=max(1, n_in), n_out=n_out))
        path = installed_builder(builder).build_FMU(script, dest=tmp)
        _trivial_fmus[key] = FmuFile(path)
    return _trivial_fmus[key]


def _raw_steps(inst, ins, outs):
    """``run(values, k0, n, h) -> wall seconds`` of ``n`` steps of ``inst`` from step ``k0``, each one
    set of all inputs, one do-step and one get of all outputs with the FMU's raw FMI functions on
    arrays built once: what a C host (and the master's fmu backend) pays per step, nothing of fmpy's
    list conversions (which would hide the FMU's own cost)."""
    import ctypes

    vin = (ctypes.c_uint32 * max(1, len(ins)))(*[inst.vr[n] for n in ins])
    vout = (ctypes.c_uint32 * max(1, len(outs)))(*[inst.vr[n] for n in outs])
    uin, yout = (ctypes.c_double * max(1, len(ins)))(), (ctypes.c_double * max(1, len(outs)))()
    ni, no = len(ins), len(outs)
    if inst.fmu_info.fmi == 3:
        f = inst.fmu._fmu
        c, set_, get_, step_ = f.component, f.fmi3SetFloat64, f.fmi3GetFloat64, f.fmi3DoStep
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        refs = [ctypes.byref(x) for x in flags] + [ctypes.byref(last)]

        def one(t, h):
            set_(c, vin, ni, uin, ni)
            step_(c, t, h, True, *refs)
            get_(c, vout, no, yout, no)
    else:
        f = inst.fmu
        c, set_, get_, step_ = f.component, f.fmi2SetReal, f.fmi2GetReal, f.fmi2DoStep

        def one(t, h):
            set_(c, vin, ni, uin)
            step_(c, t, h, 1)
            get_(c, vout, no, yout)

    def run(values, k0, n, h):
        t0 = time.perf_counter()
        for k in range(k0, k0 + n):
            for i, v in enumerate(values[k][:ni]):
                uin[i] = v
            inst._t = k * h  # the time an fmi2Fatal is reported at (the same cost for both FMUs)
            one(k * h, h)
        return time.perf_counter() - t0
    return run


@check("step_cost", f"<= {STEP_COST_RATIO:g} x a trivial pythonfmu FMU of the same shape (same process)",
       "the per-variable FMI calls every Python FMU makes dominate: this package's compiled build measures "
       "about 1.1-1.3 x (VgaActuator: 2 inputs, 19 outputs), its pure-Python path about 5 x, a do_step 10 x "
       "slower about 8 x; a build whose step is several times slower (lost its compiled modules or their "
       "C types, or a regression) fails")
def step_cost(fmu, contract):
    h = step_of(contract)
    ins, outs = _names(contract, "input"), _names(contract, "output")
    signal = drive_signal(fmu, contract)
    block, blocks = 10, 60
    values = [signal(k * h) for k in range(block * blocks)]
    trivial = trivial_fmu(fmu.fmi, len(ins), len(outs))
    t_ins, t_outs = [f"u{i}" for i in range(len(ins))], [f"y{j}" for j in range(len(outs))]
    t_fmu = t_triv = math.inf
    with Instance(fmu) as inst, Instance(trivial, name="trivial") as triv:
        run_fmu, run_triv = _raw_steps(inst, ins, outs), _raw_steps(triv, t_ins, t_outs)
        # small blocks, interleaved, the fastest of each: what the step costs, not what the machine's
        # other processes took from it
        for k0 in range(0, block * blocks, block):
            t_fmu = min(t_fmu, run_fmu(values, k0, block, h) / block)
            t_triv = min(t_triv, run_triv(values, k0, block, h) / block)
    ratio = t_fmu / t_triv
    ok = ratio <= STEP_COST_RATIO
    return [_result("step_cost", ok, f"{ratio:.3g} x ({t_fmu * 1e6:.0f} us / {t_triv * 1e6:.1f} us a step)",
                    "" if ok else f"a step of {h:g} s costs {t_fmu * 1e6:.0f} us, {ratio:.3g} times the "
                                  f"{t_triv * 1e6:.1f} us of a trivial Python FMU of the same shape")]


def run_checks(fmu, contract, names=None, on_start=None, on_result=None) -> list[CheckResult]:
    """Run the contract's behavioural checks (or those ``names``) on the open FMU ``fmu``.

    ``on_start(name)`` is called before each check (``behaviour.<check>``) and ``on_result(results)``
    with its results after it: a parent process watching the check names the one that was running
    when the FMU hung or crashed. After a check in which the FMU returned fmi2Fatal (``fmu.fatal``)
    no further check is run: the results so far are returned."""
    results = []
    missing = [v["name"] for v in contract["variables"] if v["causality"] in ("input", "output")
               and v["name"] not in fmu.var]
    if missing:
        return [CheckResult("behaviour", "error", message="not run: the FMU lacks " + ", ".join(
            f"{v['causality']} {v['name']}" for v in contract["variables"] if v["name"] in missing))]
    for name in names or contract["behaviour"]:
        c = CHECKS.get(name)
        t0 = time.perf_counter()
        if c is None:
            results.append(CheckResult(f"behaviour.{name}", "error",
                                       message=f"this vga-fmu has no behavioural check {name!r}"))
            if on_result:
                on_result(results[-1:])
            continue
        if on_start:
            on_start(f"behaviour.{name}")
        try:
            got = c.function(fmu, contract)
        except Exception as e:  # the check could not be carried out: an error, not a failure
            if getattr(fmu, "fatal", None):  # ... unless the FMU returned fmi2Fatal in it: its failure
                got = [CheckResult(f"behaviour.{name}", "fail", message=f"{fmu.fatal}; FMI allows no further "
                                   f"call to the FMU (not carried out: {type(e).__name__})")]
            else:
                got = [CheckResult(f"behaviour.{name}", "error", message=f"{type(e).__name__}: {e}")]
        dt = (time.perf_counter() - t0) / max(1, len(got))
        got = [CheckResult(r.name, r.status, r.value, r.bound, r.message, dt) for r in got]
        results += got
        if on_result:
            on_result(got)
        if getattr(fmu, "fatal", None):
            break  # FMI allows no further call to the FMU in this process (host.py): the caller decides
    return results


__all__ = ["CHECKS", "Check", "checks_for", "drive_signal", "run_checks", "OK", "WARNING", "DISCARD", "ERROR",
           "FATAL"]
