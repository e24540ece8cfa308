"""VgaActuator as a third-party host sees it (issue 8, items 1-3).

The host here is fmpy itself: ``simulate_fmu`` sets the inputs at t, steps to t + H and reads
every output there *before* it sets the next inputs; a hand-written loop does the same at variable
steps. The reference is the in-process cascade at 1e-4 s (``vga_fmu.actuator.simulate``, the
five-FMU answer). On the main of issue 8 the outputs read there were evaluated with the inputs of
the start of the step: at 1 ms the sampled U sat at the +-42 V bound (58 V RMS from the reference)
and the mean of the sampled P_elec was -373 W where E_elec rose at +395 W.
"""

import math
import random

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmuhost import FmuInstance

from vga_fmu.actuator import Actuator, simulate
from vga_fmu.parameters import default

F0 = default("m_l") * default("g")
H_REF = 1e-4
T_END = 0.2
OUTS = ("U", "I", "P_elec", "gamma", "M_fric", "F_act")


def F_fig11(t):
    return F0 + 200.0 * math.sin(2.0 * math.pi * 10.0 * t)


@pytest.fixture(scope="module")
def reference():
    ref = simulate(F_fig11, lambda t: 0.0, T_END + 2e-3, h=H_REF)
    return {k: np.asarray(v) for k, v in ref.items()}


def _signal(times, F_ref, alpha=lambda t: 0.0):
    return np.array([(t, F_ref(t), alpha(t)) for t in times],
                    dtype=[("time", float), ("F_ref", float), ("alpha", float)])


def _errors(times, values, ref, t_from=0.1):
    """RMS and max |FMU - reference| per output at the communication points from t_from on; P_elec
    against the reference's mean over the same step (the FMU's P_elec, docs/model.md)."""
    times = np.asarray(times)
    k = np.rint(times / H_REF).astype(int)
    sel = times >= t_from - 1e-12
    out = {}
    for n in OUTS:
        if n == "P_elec":
            E = ref["E_elec"]
            expect = (E[k[1:]] - E[k[:-1]]) / (times[1:] - times[:-1])
            got, s = np.asarray(values[n])[1:], sel[1:]
        else:
            expect, got, s = ref[n][k], np.asarray(values[n]), sel
        d = (got - expect)[s]
        out[n] = (float(np.sqrt(np.mean(d * d))), float(np.max(np.abs(d))))
    return out


# limits at the 1 ms step the FMU promises (measured: U 2.2 / 3.1 V, I 1.7 / 2.4 A,
# P_elec 40 / 100 W, gamma 9e-5 / 1.3e-4 rad, M_fric 2.5e-3 / 1.3e-2 N.m, F_act 0.21 / 0.30 N)
LIMITS_1MS = {"U": (3.0, 4.5), "I": (2.5, 3.5), "P_elec": (70.0, 160.0), "gamma": (1.5e-4, 2.5e-4),
              "M_fric": (5e-3, 3e-2), "F_act": (0.3, 0.5)}


@pytest.mark.parametrize("H,scale", [(1e-3, 1.0), (5e-4, 0.4)])
def test_outputs_at_the_communication_points_are_the_internal_trajectory(fmu_paths, reference, H, scale):
    """fmpy.simulate_fmu at 1 ms and 0.5 ms: every output a host reads after a step is the
    cascade's value there (the 0.5 ms limits are 0.4 of the 1 ms ones)."""
    times = np.arange(0.0, T_END + H / 2, H)
    r = simulate_fmu(str(fmu_paths["VgaActuator"]), stop_time=T_END, output_interval=H,
                     input=_signal(times, F_fig11), start_values={"hold": False})  # the paper's cascade
    assert np.allclose(r["time"], times)
    err = _errors(r["time"], r, reference)
    for n, (rms, mx) in err.items():
        assert rms < scale * LIMITS_1MS[n][0] and mx < scale * LIMITS_1MS[n][1], (n, rms, mx)
    sel = r["time"] >= 0.1
    assert -36.0 < r["U"][sel].min() < -30.0 and 30.0 < r["U"][sel].max() < 36.0  # never at +-42 V


# measured: U 1.3 / 3.2 V, I 1.3 / 4.9 A, P_elec 29 / 132 W, gamma 5.6e-5 / 1.4e-4 rad,
# M_fric 9e-3 / 7.4e-2 N.m (near the speed reversals), F_act 0.13 / 0.32 N
LIMITS_VARIABLE = {"U": (2.5, 4.5), "I": (2.5, 6.5), "P_elec": (60.0, 180.0), "gamma": (1.5e-4, 2.5e-4),
                   "M_fric": (2e-2, 0.12), "F_act": (0.3, 0.5)}


def test_outputs_at_variable_steps(fmu_paths, reference):
    """Steps of 0.3-1 ms drawn at random, the outputs read before the next inputs are set."""
    rng = random.Random(11)
    steps, total = [], 0
    while total < T_END / H_REF:
        n = rng.randint(3, 10)
        steps.append(n)
        total += n
    inst = FmuInstance(fmu_paths["VgaActuator"], "act", [])
    try:
        k, times, rows = 0, [0.0], {n: [] for n in OUTS}
        for n, v in zip(OUTS, inst.get(list(OUTS))):
            rows[n].append(v)
        for n in steps:
            t = k * H_REF
            inst.set_many(["F_ref", "alpha"], [F_fig11(t), 0.0])
            inst.fmu.doStep(t, n * H_REF)
            k += n
            times.append(k * H_REF)
            for name, v in zip(OUTS, inst.get(list(OUTS))):
                rows[name].append(v)
    finally:
        inst.free()
    keep = [j for j, t in enumerate(times) if t <= T_END + 1e-12]
    err = _errors([times[j] for j in keep], {n: [rows[n][j] for j in keep] for n in OUTS}, reference)
    for n, (rms, mx) in err.items():
        assert rms < LIMITS_VARIABLE[n][0] and mx < LIMITS_VARIABLE[n][1], (n, rms, mx)


def test_feedthrough_outputs_follow_new_inputs(fmu_paths):
    """After a step the outputs belong to the inputs as the FMU continued them; once the host sets
    inputs, the feedthrough outputs (F_act, U) are those of the set values, exactly as the library
    evaluates them, and the states (gamma, I) do not move."""
    inst = FmuInstance(fmu_paths["VgaActuator"], "act", [])
    act = Actuator()
    try:
        for k in range(20):
            t = k * 1e-3
            inst.set_many(["F_ref", "alpha"], [F_fig11(t), 0.0])
            inst.fmu.doStep(t, 1e-3)
        after_step = inst.get(["F_act", "U", "gamma", "I"])
        inst.set_many(["F_ref", "alpha"], [F0 + 500.0, 0.1])
        moved = inst.get(["F_act", "U", "gamma", "I"])
        assert moved[2:] == after_step[2:]
        assert moved[0] != after_step[0] and moved[1] != after_step[1]
        # the library, put in the FMU's state, gives the same F_act and U for the set inputs
        act.drive.gamma, act.drive.I = moved[2], moved[3]
        F, _, _, _, _, _ = act.outputs(F0 + 500.0, 0.1)
        assert F == pytest.approx(moved[0], rel=1e-12)
    finally:
        inst.free()


def test_sampled_P_elec_integrates_exactly_to_E_elec(fmu_paths):
    """P_elec is the mean over the last communication step: its samples times the steps add up
    to E_elec at every point, at any step, including the start-up correction (E2)."""
    times = np.cumsum([0.0] + [1e-3, 4e-4, 7e-4, 1e-3, 5e-4] * 60)
    r = simulate_fmu(str(fmu_paths["VgaActuator"]), stop_time=float(times[-1]), output_interval=1e-3,
                     input=_signal(times, F_fig11))
    t, P, E = r["time"], r["P_elec"], r["E_elec"]
    assert P[0] == 0.0 and E[0] == 0.0
    assert np.cumsum(P[1:] * np.diff(t)) == pytest.approx(E[1:] - E[0], rel=1e-9, abs=1e-9)
    assert E[-1] > 50.0  # not trivially zero


# --- item 2: steps beyond the contract -------------------------------------------------------


@pytest.mark.parametrize("H,warns", [(1e-3, False), (2e-3, True), (5e-3, True)])
def test_a_step_beyond_the_validated_limit_logs_one_warning(fmu_paths, H, warns):
    logs = []
    inst = FmuInstance(fmu_paths["VgaActuator"], "act", logs)
    try:
        for k in range(5):
            inst.fmu.doStep(k * H, H)  # OK status all the same
    finally:
        inst.free()
    warnings = [m for st, m in logs if st == 1]
    if warns:
        assert len(warnings) == 1, logs
        assert f"communication step {H} s" in warnings[0] and "validated limit of 0.001 s" in warnings[0]
    else:
        assert warnings == [], logs


def test_fmpy_default_output_interval_is_warned(fmu_paths):
    """simulate_fmu without output_interval over 10 s runs at 16 ms (fmpy doubles the default step
    to at most 1000 intervals): the FMU says so through the host's logger."""
    msgs = []
    simulate_fmu(str(fmu_paths["VgaActuator"]), stop_time=10.0, debug_logging=True,
                 logger=lambda _c, _i, status, _cat, msg: msgs.append((status, msg.decode())))
    warned = [m for st, m in msgs if st == 1 and "validated limit" in m]
    assert len(warned) == 1 and "communication step 0.016 s" in warned[0], msgs[:5]


# --- item 3: start at equilibrium ------------------------------------------------------------


@pytest.mark.parametrize("alpha,F_ref", [(0.05, F0), (0.2, 3000.0), (-0.3, 5000.0)])
def test_start_at_equilibrium_has_no_transient(fmu_paths, alpha, F_ref):
    """F_ref and alpha held from a start off the design position: F_act = F_ref from the first
    point on, no power (on the main of issue 8, at alpha = 0.05: 32 N and a 1 kW spike)."""
    inst = FmuInstance(fmu_paths["VgaActuator"], "act", [], F_ref=F_ref, alpha=alpha)
    try:
        rows = [inst.get(["F_act", "P_elec", "I", "gamma"])]
        for k in range(300):
            inst.fmu.doStep(k * 1e-3, 1e-3)
            rows.append(inst.get(["F_act", "P_elec", "I", "gamma"]))
    finally:
        inst.free()
    F = np.array([r[0] for r in rows])
    P = np.array([r[1] for r in rows])
    assert np.max(np.abs(F - F_ref)) < 1e-6
    lib = Actuator()
    lib.set_equilibrium(F_ref, alpha)
    I_hold = lib.drive.I
    assert rows[-1][2] == pytest.approx(I_hold, abs=1e-9)  # zero, or the least holding current
    assert np.max(np.abs(P)) <= default("R") * I_hold ** 2 * 1.000001 + 1e-9  # only R I^2
    assert rows[-1][3] == pytest.approx(rows[0][3], abs=1e-12)  # the arm does not move


def test_start_at_equilibrium_false_is_the_old_start(fmu_paths):
    inst = FmuInstance(fmu_paths["VgaActuator"], "act", [], alpha=0.05, start_at_equilibrium=False)
    try:
        assert inst.get(["gamma"])[0] == 0.0
        F = []
        for k in range(20):
            inst.fmu.doStep(k * 1e-3, 1e-3)
            F.append(inst.get(["F_act"])[0])
    finally:
        inst.free()
    assert max(abs(f - F0) for f in F) > 20.0  # the transient the equilibrium start removes


def test_start_outside_the_force_range_is_clamped_and_warned(fmu_paths):
    logs = []
    inst = FmuInstance(fmu_paths["VgaActuator"], "act", logs, F_ref=9000.0)
    try:
        assert inst.get(["gamma"])[0] == pytest.approx(default("gamma_max"))
    finally:
        inst.free()
    assert any(st == 1 and "outside the force range" in m for st, m in logs), logs


def test_design_position_start_is_unchanged(fmu_paths):
    """At F_ref = m_l g and alpha = 0 (the Fig. 11 start) the equilibrium is the design position:
    both starts give the same run, to the last bit."""
    runs = []
    for eq in (True, False):
        inst = FmuInstance(fmu_paths["VgaActuator"], "act", [], start_at_equilibrium=eq)
        try:
            rows = []
            for k in range(50):
                inst.set_many(["F_ref", "alpha"], [F_fig11(k * 1e-3), 0.0])
                inst.fmu.doStep(k * 1e-3, 1e-3)
                rows.append(inst.outputs())
        finally:
            inst.free()
        runs.append(rows)
    assert runs[0] == runs[1]
