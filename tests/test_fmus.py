"""Every built FMU: validation, contract, standalone simulation = library, state, errors."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmuhost import FmuInstance as _Instance

from vga_fmu.control import AngleController, CurrentController, ForceController
from vga_fmu.drive import Drive
from vga_fmu.fmi.build import slave_class
from vga_fmu.contract import load
from vga_fmu.contract.host import FmuFile
from vga_fmu.contract.interface import check_interface
from vga_fmu.fmi.models import FMU_MODULES
from vga_fmu.kinematics import Kinematics
from vga_fmu.parameters import Friction, Geometry, Motor

NAMES = list(FMU_MODULES)
H = 1e-4


def test_every_fmu_validates_with_no_problems(fmu_paths):
    for name in NAMES:
        assert validate_fmu(str(fmu_paths[name])) == [], name


def test_every_fmu_matches_its_published_contract(fmu_paths):
    """The interface of every build is its published contract (vga_fmu.contract; tests/test_contract.py
    holds the contract data against the classes and runs vga-fmu check)."""
    for name in NAMES:
        bad = [r for r in check_interface(FmuFile(fmu_paths[name]), load(name)) if r.status != "pass"]
        assert not bad, f"{name}: {[r.message for r in bad]}; run python -m vga_fmu.contract"


def test_every_variable_has_unit_and_description(fmu_paths):
    for name in NAMES:
        md = read_model_description(str(fmu_paths[name]))
        assert md.description, name
        for v in md.modelVariables:
            assert v.description, f"{name}.{v.name}"
            if v.type == "Real":
                assert v.unit, f"{name}.{v.name}"


def test_output_dependencies_declare_feedthrough(fmu_paths):
    md = read_model_description(str(fmu_paths["VgaDrive"]))
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert deps["gamma"] == [] and deps["I"] == [] and deps["P_elec"] == ["U"]
    md = read_model_description(str(fmu_paths["VgaKinematics"]))
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert deps["F_act"] == ["alpha", "gamma"]


# ---------------------------------------------------------------------------
# standalone simulation with fmpy.simulate_fmu against the library
# fmpy applies the inputs at t_k, steps to t_k+1 and records there, so the
# recorded output at t_k+1 is the FMU's output after the step with u(t_k) held.

T_STOP = 0.05
TIME = np.arange(0.0, T_STOP + H / 2, H)


def _signal(**cols):
    dtype = [("time", float)] + [(k, float) for k in cols]
    return np.array(list(zip(TIME, *cols.values())), dtype=dtype)


def _sim(path, inputs, outputs, **start):
    return simulate_fmu(str(path), input=inputs, output=outputs, step_size=H, output_interval=H,
                        stop_time=T_STOP, start_values=start)


def test_kinematics_fmu_equals_library(fmu_paths):
    alpha = 0.2 * np.sin(2 * np.pi * 20 * TIME)
    gamma = np.linspace(-1.5, 1.5, len(TIME))
    r = _sim(fmu_paths["VgaKinematics"], _signal(alpha=alpha, gamma=gamma), list(Kinematics.OUTPUTS))
    k = Kinematics(Geometry())
    for j in range(len(TIME) - 1):
        ref = k.evaluate(alpha[j], gamma[j])
        got = [r[n][j + 1] for n in Kinematics.OUTPUTS]
        assert got == pytest.approx(ref, rel=1e-12, abs=1e-9)


def test_kinematics_fmu_parameters(fmu_paths):
    r = _sim(fmu_paths["VgaKinematics"], _signal(alpha=0 * TIME, gamma=0 * TIME), ["F_act"], m_l=500.0)
    assert r["F_act"][-1] == pytest.approx(500.0 * 9.81)


@pytest.mark.parametrize("friction", [True, False])
def test_drive_fmu_equals_library(fmu_paths, friction):
    U = 30.0 * np.sin(2 * np.pi * 40 * TIME)
    Md = np.full_like(TIME, 20.0)
    outs = ["gamma", "gamma_dot", "omega_m", "I", "M_rel", "M_fric", "P_elec"]
    r = _sim(fmu_paths["VgaDrive"], _signal(U=U, M_d=Md), outs, friction=friction, gamma_start=0.1)
    d = Drive(Motor(), Friction() if friction else None, gamma_start=0.1)
    for j in range(len(TIME) - 1):
        d.step(U[j], Md[j], H)
        ref = [d.gamma, d.gamma_dot, d.omega_m, d.I, d.M_rel, d.M_fric, U[j] * d.I]
        assert [r[n][j + 1] for n in outs] == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_drive_fmu_speed_imposed_mode(fmu_paths):
    w = np.full_like(TIME, 100.0)
    r = _sim(fmu_paths["VgaDrive"], _signal(U=0 * TIME, M_d=0 * TIME, omega_imposed=w),
             ["omega_m", "M_fric"], speed_imposed=True)
    assert r["omega_m"][-1] == pytest.approx(100.0)
    assert r["M_fric"][-1] == pytest.approx(0.2 + 0.004 * 100.0, rel=1e-6)


def _check_controller(path, cls, in_names, out_names, u1, u2):
    r = _sim(path, _signal(**{in_names[0]: u1, in_names[1]: u2}), out_names)
    c = cls()
    for j in range(len(TIME) - 1):
        c.step(u1[j], u2[j], H)
        ref = c.output(u1[j], u2[j])
        ref = list(ref) if isinstance(ref, tuple) else [ref]
        assert [r[n][j + 1] for n in out_names] == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_current_controller_fmu_equals_library(fmu_paths):
    _check_controller(fmu_paths["VgaCurrentController"], CurrentController, ("M_ref", "I"), ["U", "I_ref"],
                      2.0 * np.sin(2 * np.pi * 30 * TIME), 10.0 * np.cos(2 * np.pi * 30 * TIME))


def test_angle_controller_fmu_equals_library(fmu_paths):
    _check_controller(fmu_paths["VgaAngleController"], AngleController, ("gamma_ref", "gamma"), ["M_ref"],
                      0.1 * np.sin(2 * np.pi * 10 * TIME), 0.05 * np.sin(2 * np.pi * 10 * TIME - 0.3))


def test_force_controller_fmu_equals_library(fmu_paths):
    F0 = 350 * 9.81
    _check_controller(fmu_paths["VgaForceController"], ForceController, ("F_ref", "F_act"), ["gamma_ref"],
                      F0 + 200 * np.sin(2 * np.pi * 10 * TIME), F0 + 150 * np.sin(2 * np.pi * 10 * TIME - 0.2))


def test_drive_fmu_gives_the_same_answer_for_any_communication_step(fmu_paths):
    """Constant voltage, so the hold is exact: only the integration differs."""
    finals = []
    for h in (1e-3, 1e-4, 3.7e-5):
        r = simulate_fmu(str(fmu_paths["VgaDrive"]), step_size=h, output_interval=h, stop_time=0.05,
                         start_values={"U": 20.0, "M_d": 10.0}, output=["gamma", "I", "M_fric"])
        finals.append([r[n][-1] for n in ("gamma", "I", "M_fric")])
    for f in finals[1:]:
        assert f == pytest.approx(finals[0], rel=1e-3)


# ---------------------------------------------------------------------------
# instance-level checks, for every FMU


def _drive_inputs(inst, k):
    """Non-trivial, in-range input values for step k."""
    for idx, v in enumerate(inst.inputs()):
        start = float(v.start)
        val = start + 0.05 * max(1.0, abs(start)) * math.sin(0.1 * k + 1 + 2 * idx)
        if v.max is not None:
            val = max(min(val, float(v.max)), float(v.min))
        inst.set(v.name, val)


@pytest.mark.parametrize("name", NAMES)
def test_state_round_trip(fmu_paths, name):
    logs = []
    inst = _Instance(fmu_paths[name], name, logs)
    try:
        for k in range(30):
            _drive_inputs(inst, k)
            inst.fmu.doStep(k * H, H)
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)

        def run_on(k0):
            ys = []
            for k in range(k0, k0 + 30):
                _drive_inputs(inst, k)
                ys.append(inst.outputs())
                inst.fmu.doStep(k * H, H)
            return ys

        first = run_on(30)
        inst.fmu.setFMUstate(state)
        again = run_on(30)
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        third = run_on(30)
        assert first == again == third
        assert first[0] != first[-1]  # the FMU state actually evolved / outputs moved
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_input_is_refused_with_logged_reason(fmu_paths, name, bad):
    logs = []
    inst = _Instance(fmu_paths[name], name, logs)
    try:
        if not inst.inputs():
            pytest.skip(f"{name} has no inputs (its outputs depend on time and parameters only)")
        _drive_inputs(inst, 0)
        inst.fmu.doStep(0.0, H)
        before = inst.outputs()
        victim = inst.inputs()[0].name
        inst.set(victim, bad)
        assert all(math.isfinite(y) for y in inst.outputs())  # never a NaN output
        with pytest.raises(FMICallException):
            inst.fmu.doStep(H, H)
        assert any(victim in m and "not finite" in m for _, m in logs), logs
        assert inst.outputs() == before  # nothing lost, nothing changed
        _drive_inputs(inst, 0)  # recovers once the input is valid again
        inst.fmu.doStep(H, H)
    finally:
        inst.free()


@pytest.mark.parametrize("name", NAMES)
def test_invalid_parameter_is_refused_with_logged_reason(fmu_paths, name):
    params = [v for v in read_model_description(str(fmu_paths[name])).modelVariables
              if v.causality == "parameter" and v.type == "Real"]
    from vga_fmu.parameters import PARAMETERS, POSITIVE
    if not params:
        pytest.skip(f"{name} has no Real parameter")
    victim = next((v.name for v in params if PARAMETERS[v.name].rule == POSITIVE), None)
    bad, why = -1.0, ("positive",)
    if victim is None:  # no positive parameter: one above its range
        victim = params[0].name
        lo, hi, _ = PARAMETERS[victim].limits
        bad, why = hi + (hi - lo) + 1.0, ("outside its physical range", "must be within")
    logs = []
    inst = _Instance(fmu_paths[name], name, logs, **{victim: bad})
    try:
        with pytest.raises(FMICallException):
            inst.fmu.doStep(0.0, H)
        assert any(f"parameter {victim}" in m and any(w in m for w in why) for _, m in logs), logs
    finally:
        inst.free()


def test_out_of_range_alpha_is_refused(fmu_paths):
    logs = []
    inst = _Instance(fmu_paths["VgaKinematics"], "k", logs)
    try:
        inst.set("alpha", 2.0)
        with pytest.raises(FMICallException):
            inst.fmu.doStep(0.0, H)
        assert any("alpha" in m and "outside its range" in m for _, m in logs)
    finally:
        inst.free()


def test_tunable_parameter_change_keeps_the_state(fmu_paths):
    logs = []
    inst = _Instance(fmu_paths["VgaAngleController"], "a", logs)
    try:
        inst.set("gamma_ref", 0.1)
        for k in range(50):
            inst.fmu.doStep(k * H, H)
        (m1,) = inst.outputs()
        inst.set("P_a", 3000.0)  # tunable: the integral and filter states carry over
        (m2,) = inst.outputs()
        c = AngleController()
        for _ in range(50):
            c.step(0.1, 0.0, H)
        assert m1 == pytest.approx(c.output(0.1, 0.0))
        from vga_fmu.parameters import AngleControl
        c2 = AngleController(AngleControl(P_a=3000.0))
        c2.set_state(c.get_state())
        assert m2 == pytest.approx(c2.output(0.1, 0.0))
    finally:
        inst.free()


@pytest.mark.parametrize("name,param,value", [("VgaDrive", "gamma_start", 1.0),
                                              ("VgaActuator", "gamma_start", 0.3),
                                              ("VgaActuator", "start_at_equilibrium", False)])
def test_fixed_parameter_cannot_change_after_initialization(fmu_paths, name, param, value):
    """The write of a fixed parameter after initialization is refused and logged at error level;
    the instance keeps its value and goes on working (on the main of issue 9 every later doStep
    failed, even after writing the old value back)."""
    logs = []
    inst = _Instance(fmu_paths[name], "d", logs)
    try:
        before = inst.outputs()
        start = inst.get([param])[0] if param != "start_at_equilibrium" else None
        inst.set(param, value)
        assert any(st == 3 and param in m and "fixed" in m and "ignored" in m for st, m in logs), logs
        for k in range(3):
            inst.fmu.doStep(k * 1e-3, 1e-3)  # raises on a non-OK status
        if start is not None:
            assert inst.get([param])[0] == start
        assert all(math.isfinite(v) for v in inst.outputs()) and len(before) == len(inst.outputs())
    finally:
        inst.free()


def test_slave_interface_matches_model_description(fmu_paths):
    for name in NAMES:
        md = read_model_description(str(fmu_paths[name]))
        assert [v.name for v in md.modelVariables] == [r["name"] for r in slave_class(name).interface()]


@pytest.mark.parametrize("name", NAMES)
def test_bundled_code_needs_only_the_standard_library(fmu_paths, name, tmp_path):
    """Run each FMU's bundled script on an interpreter without site-packages (-S -E):
    the model code and the bundled vga_fmu/pythonfmu must import and step."""
    import subprocess
    import sys
    import zipfile

    with zipfile.ZipFile(fmu_paths[name]) as z:
        z.extractall(tmp_path)
    res = tmp_path / "resources"
    module = (res / "slavemodule.txt").read_text().strip()
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import importlib\n"
        f"m = importlib.import_module('{module}')\n"
        f"s = m.{name}(instance_name='bare')\n"
        "s.exit_initialization_mode()\n"
        "assert all(s.do_step(k * 1e-4, 1e-4) for k in range(10))\n"
        "print(s.get_real(list(range(len(s.vars)))) and 'ok')\n"
        "assert 'numpy' not in sys.modules and 'vga_fmu.cosim' not in sys.modules\n"
    )
    out = subprocess.run([sys.executable, "-S", "-E", "-c", code, str(res)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_loading_an_fmu_leaves_the_host_sys_path_alone(fmu_paths):
    """pythonfmu inserts the FMU's resources first on sys.path; the slave takes it out again,
    so the bundled vga_fmu subset never shadows the host's package (nor in spawned workers)."""
    import sys

    before = list(sys.path)
    inst = _Instance(fmu_paths["VgaKinematics"], "k", [])
    try:
        assert sys.path == before
    finally:
        inst.free()


# ---------------------------------------------------------------------------
# issue 9: absurd inputs, tiny steps, foreign states, where a refusal lands


def _errors(logs):
    return [m for st, m in logs if st >= 3]


def test_every_input_of_every_fmu_declares_a_range(fmu_paths):
    from vga_fmu.fmi.units import INPUT_RANGES

    for name in NAMES:
        for v in read_model_description(str(fmu_paths[name])).modelVariables:
            if v.causality == "input":
                assert v.min is not None and v.max is not None, f"{name}.{v.name}"
                if v.name in INPUT_RANGES:  # the one range of that signal, whichever FMU takes it
                    assert (float(v.min), float(v.max)) == INPUT_RANGES[v.name][:2], f"{name}.{v.name}"
                assert float(v.min) <= float(v.start) <= float(v.max), f"{name}.{v.name}"


@pytest.mark.parametrize("name,victim,value", [("VgaDrive", "U", 1e300), ("VgaAngleController", "gamma_ref", 1.7e308),
                                               ("QuarterCar", "z_r", 1.7e308), ("VgaDrive", "U", 500.0),
                                               ("Skyhook", "travel", -2.0)])
def test_finite_but_absurd_input_is_refused_like_a_nan(fmu_paths, name, victim, value):
    """Issue 9, item 1: U = 1e300 gave P_elec = inf, gamma_ref = 1.7e308 M_ref = inf, z_r = 1.7e308
    F_tyre_dyn = NaN, all with status OK. Now refused: logged at error level naming the variable, the
    step refused, the state kept, the outputs finite; valid again once the input is."""
    logs = []
    inst = _Instance(fmu_paths[name], name, logs)
    try:
        _drive_inputs(inst, 0)
        inst.fmu.doStep(0.0, 1e-3)
        before = inst.outputs()
        inst.set(victim, value)
        assert any(victim in m and "outside its range" in m for m in _errors(logs)), logs  # at fmi2SetReal
        assert inst.outputs() == before
        with pytest.raises(FMICallException):
            inst.fmu.doStep(1e-3, 1e-3)
        assert inst.outputs() == before
        _drive_inputs(inst, 0)
        inst.fmu.doStep(1e-3, 1e-3)
        assert all(math.isfinite(y) for y in inst.outputs())
    finally:
        inst.free()


def test_non_finite_output_is_never_returned_with_ok(fmu_paths):
    """An extreme parameter whose outputs would overflow (F_s0 (15) = m_l g l l_s0 / (l_a h0) at m_l =
    1e307) is outside its declared range: refused naming it, the last valid outputs kept and the next
    step refused (on the main of issue 9: F_act = inf with status OK)."""
    logs = []
    inst = _Instance(fmu_paths["VgaKinematics"], "k", logs)
    try:
        inst.set("gamma", 0.5)
        before = inst.outputs()
        inst.set("m_l", 1e307)
        ys = inst.outputs()
        assert ys == before and all(math.isfinite(y) for y in ys)
        assert any("m_l" in m and "range" in m for m in _errors(logs)), logs
        with pytest.raises(FMICallException):
            inst.fmu.doStep(0.0, H)
        inst.set("m_l", 350.0)
        inst.fmu.doStep(0.0, H)
        assert inst.outputs() == before  # the valid outputs of the restored parameter
    finally:
        inst.free()


def test_tiny_internal_step_is_refused_not_run(fmu_paths):
    """Issue 9, item 2: dt_max = 1e-12 passed the '> 0' rule and doStep never returned (1e8 substeps)."""
    import time

    logs = []
    inst = _Instance(fmu_paths["VgaDrive"], "d", logs, dt_max=1e-12)
    try:
        assert any("dt_max" in m and "at least 1e-07" in m for m in _errors(logs)), logs  # at exitInitialization
        t0 = time.perf_counter()
        with pytest.raises(FMICallException):
            inst.fmu.doStep(0.0, 1e-3)
        assert time.perf_counter() - t0 < 1.0
    finally:
        inst.free()


def test_a_step_of_too_many_substeps_is_refused_and_the_instance_goes_on(fmu_paths):
    import time

    logs = []
    inst = _Instance(fmu_paths["VgaActuator"], "a", logs, dt_max=1e-7)
    try:
        inst.fmu.doStep(0.0, 1e-3)
        before = inst.outputs()
        t0 = time.perf_counter()
        with pytest.raises(FMICallException):
            inst.fmu.doStep(1e-3, 1.0)  # 1e7 substeps of 1e-7 s
        assert time.perf_counter() - t0 < 1.0
        assert any("more than 100000 internal substeps" in m and "dt_max = 1e-07 s" in m for m in _errors(logs))
        assert inst.outputs() == before
        inst.fmu.doStep(1e-3, 1e-3)
    finally:
        inst.free()


def _driven(name, fmu_paths, logs, n=20):
    inst = _Instance(fmu_paths[name], name, logs)
    for k in range(n):
        _drive_inputs(inst, k)
        inst.fmu.doStep(k * 1e-3, 1e-3)
    return inst


@pytest.mark.parametrize("how", ["serialized", "in memory", "garbage"])
def test_foreign_fmu_state_is_refused_and_the_instance_keeps_working(fmu_paths, how):
    """Issue 9, item 4: a VgaDrive state set on VgaActuator was accepted (OK) and the instance stayed
    broken. pythonfmu 0.7 gives fmi2OK or fmi2Fatal (the instance released) for these calls, nothing
    between: so the state is refused at fmi2SetFMUstate with an error log, the instance keeps its own
    state, and the next fmi2DoStep is refused once (fmi2Discard); later steps go on from the kept state."""
    logs, other_logs = [], []
    act = _driven("VgaActuator", fmu_paths, logs)
    drive = _driven("VgaDrive", fmu_paths, other_logs)
    try:
        own = act.fmu.getFMUstate()
        expected = []
        for k in range(20, 25):
            _drive_inputs(act, k)
            act.fmu.doStep(k * 1e-3, 1e-3)
            expected.append(act.outputs())
        act.fmu.setFMUstate(own)
        before = act.outputs()
        if how == "serialized":
            state = act.fmu.deSerializeFMUstate(drive.fmu.serializeFMUstate(drive.fmu.getFMUstate()))
        elif how == "in memory":
            state = drive.fmu.getFMUstate()
        else:
            state = act.fmu.deSerializeFMUstate(b"\xff\x00 not a state")  # was fmi2Fatal
        act.fmu.setFMUstate(state)  # fmi2OK: pythonfmu has no other non-fatal status here
        assert any("fmi2SetFMUstate refused" in m for m in _errors(logs)), logs
        assert act.outputs() == before
        with pytest.raises(FMICallException):
            act.fmu.doStep(20e-3, 1e-3)  # the refusal, reported once
        got = []
        for k in range(20, 25):
            _drive_inputs(act, k)
            act.fmu.doStep(k * 1e-3, 1e-3)
            got.append(act.outputs())
        assert got == expected  # the instance went on from its own state
    finally:
        act.free()
        drive.free()


def test_state_is_tagged_with_the_model_and_a_format_version(fmu_paths):
    logs = []
    inst = _Instance(fmu_paths["VgaDrive"], "d", logs)
    try:
        blob = bytes(inst.fmu.serializeFMUstate(inst.fmu.getFMUstate()))
        state = json.loads(blob)
        assert state["fmu"] == "VgaDrive" and state["format"] == 1
        state["format"] = 2
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(json.dumps(state).encode()))
        assert any("format 2" in m and "reads format 1" in m for m in _errors(logs)), logs
    finally:
        inst.free()


def test_where_refusals_land(fmu_paths):
    """Issue 9, item 5: pythonfmu 0.7 returns fmi2OK from fmi2SetReal and fmi2ExitInitializationMode
    whatever the slave does, short of an exception (fmi2Fatal, instance released). So a NaN input or
    an invalid parameter is logged at error level during that very call, which returns fmi2OK, and
    the next fmi2DoStep returns fmi2Discard (docs/model.md, "FMU semantics")."""
    logs = []
    inst = _Instance(fmu_paths["VgaDrive"], "d", logs, R=-1.0)  # exitInitializationMode returned OK
    try:
        assert any("parameter R" in m and "positive" in m for m in _errors(logs)), logs
        with pytest.raises(FMICallException, match="discard"):
            inst.fmu.doStep(0.0, H)
    finally:
        inst.free()
    logs = []
    inst = _Instance(fmu_paths["VgaDrive"], "d", logs)
    try:
        inst.set("U", math.nan)  # returned OK
        assert any("input U = nan" in m for m in _errors(logs)), logs
        with pytest.raises(FMICallException, match="discard"):
            inst.fmu.doStep(0.0, H)
    finally:
        inst.free()


def test_a_very_short_step_does_not_blow_up_the_input_continuation(fmu_paths):
    """(E1) continues the inputs with the slope of the last step: after a 1e-300 s step a 1 mm road
    change gave a_s = 9e294 m/s2 with status OK. Such a step now holds the inputs, with a warning."""
    logs = []
    inst = _Instance(fmu_paths["QuarterCar"], "q", logs)
    try:
        for k in range(5):
            inst.fmu.doStep(k * 1e-3, 1e-3)
        inst.fmu.doStep(5e-3, 1e-300)
        inst.set("z_r", 0.001)
        inst.fmu.doStep(5e-3, 1e-3)
        a_s, z_u = inst.get(["a_s", "z_u"])
        assert abs(a_s) < 1.0 and 0.0 <= z_u < 0.001
        assert any(st == 1 and "z_r continued linearly" in m and "holds the inputs" in m for st, m in logs), logs
        inst.fmu.doStep(6e-3, 1e-3)  # and on, with (E1) again
    finally:
        inst.free()


def test_every_input_range_is_documented_with_its_reason():
    from vga_fmu.fmi.units import INPUT_RANGES

    text = (Path(__file__).parent.parent / "docs" / "model.md").read_text()
    for name, (_, _, why) in INPUT_RANGES.items():
        assert f"| `{name}` |" in text and why in text, name


def test_output_guard_tells_an_overflowing_sum_from_a_non_finite_output():
    """The guard sums the outputs (inf and NaN propagate); finite outputs whose sum overflows pass."""
    base = slave_class("VgaKinematics")

    class Huge(base):
        """Outputs near the largest float."""

        def compute_outputs(self):
            super().compute_outputs()
            self.F_act = self.F_spring = 1.5e308

    s = Huge(instance_name="huge", resources=None)
    s.exit_initialization_mode()
    out = [r["name"] for r in s.interface()].index("F_act")
    assert s.get_real([out]) == [1.5e308] and s._bad_output is None and s.do_step(0.0, H)
