"""VgaActuator: the composite FMU against the fine-step five-FMU answer (the library cascade).

The generic checks (validation, contract snapshot, units, state round trip,
non-finite inputs, invalid parameters, bare interpreter) run for it in
test_fmus.py through FMU_MODULES; this file checks what is particular to it.
"""

import math
import random

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from vga_fmu.actuator import Actuator, simulate
from vga_fmu.coupling import Coupled, InputExtrapolation, extrapolate
from vga_fmu.parameters import default

F0 = default("m_l") * default("g")
H_REF = 1e-4  # the fine reference: simulate(..., h=1e-4) = five FMUs at 1e-4 s
T_FIG11 = 0.2


def fig11_F_ref(t):
    """The Fig. 11 case: 10 Hz, 200 N around the nominal load, alpha = 0."""
    return F0 + 200.0 * math.sin(2.0 * math.pi * 10.0 * t)


@pytest.fixture(scope="module")
def fig11_reference():
    return simulate(fig11_F_ref, lambda t: 0.0, T_FIG11, h=H_REF)


class Instance:
    """One VgaActuator instance through fmpy's FMU2Slave (a C-level FMI host)."""

    def __init__(self, path, **start):
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.logs = []
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="act")
        self.fmu.instantiate(loggingOn=True)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in start.items():
            if self.types[k] == "Boolean":
                self.fmu.setBoolean([self.vr[k]], [bool(v)])
            else:
                self.fmu.setReal([self.vr[k]], [float(v)])
        self.fmu.exitInitializationMode()

    def set(self, **values):
        self.fmu.setReal([self.vr[k] for k in values], [float(v) for v in values.values()])

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def couple(path, steps_in_ref_samples, F_ref, alpha=lambda t: 0.0, outputs=("F_act",), **start):
    """Drive the FMU over communication steps given in multiples of H_REF.

    Returns (k_ref, rows): the reference-sample index of each communication
    point and the outputs read there (inputs set first, outputs read, then the
    step), the way a vehicle master couples it.
    """
    inst = Instance(path, **start)
    try:
        k, ks, rows = 0, [], []
        for n in steps_in_ref_samples:
            t = k * H_REF
            inst.set(F_ref=F_ref(t), alpha=alpha(t))
            ks.append(k)
            rows.append(inst.get(*outputs))
            inst.fmu.doStep(t, n * H_REF)
            k += n
        return ks, rows
    finally:
        inst.free()


def rms_vs_reference(ks, rows, ref, j=0, key="F_act"):
    e = [row[j] - ref[key][k] for k, row in zip(ks, rows)]
    return math.sqrt(sum(x * x for x in e) / len(e))


def variable_steps(total, seed=5):
    rng = random.Random(seed)
    steps, s = [], 0
    while s < total:
        n = min(rng.choice([2, 3, 5, 7, 10]), total - s)  # 0.2 ... 1 ms
        steps.append(n)
        s += n
    return steps


N_FIG11 = int(round(T_FIG11 / H_REF))


@pytest.mark.parametrize("steps, limit", [
    ([10] * (N_FIG11 // 10), 2.0),  # 1 ms
    ([5] * (N_FIG11 // 5), 2.0),  # 0.5 ms
    (variable_steps(N_FIG11), 2.0),  # variable, 0.2 ... 1 ms
])
def test_fig11_F_act_matches_the_fine_five_fmu_answer(fmu_paths, fig11_reference, steps, limit):
    ks, rows = couple(fmu_paths["VgaActuator"], steps, fig11_F_ref)
    assert ks[-1] * H_REF > 0.19
    assert rms_vs_reference(ks, rows, fig11_reference) < limit


def test_holding_the_inputs_would_miss_the_target(fig11_reference):
    """Why (E1)/(E2) exist: the same Actuator with F_ref held over 1 ms steps is far off."""
    act = Actuator()
    e = []
    for k in range(N_FIG11 // 10):
        t = k * 1e-3
        e.append(act.evaluate(fig11_F_ref(t), 0.0)["F_act"] - fig11_reference["F_act"][10 * k])
        act.advance(fig11_F_ref(t), 0.0, 1e-3)
    assert math.sqrt(sum(x * x for x in e) / len(e)) > 4.0


def test_inputs_linear_in_time_give_exactly_the_fine_answer(fmu_paths):
    """F_ref and alpha ramps at 1 ms steps: (E1) and the start-up correction (E2) are exact,
    so every output from the second communication point on equals the 1e-4 s cascade."""
    F_ref = lambda t: F0 + 3000.0 * t  # noqa: E731
    alpha = lambda t: 0.5 * t  # noqa: E731
    outs = ("F_act", "P_elec", "E_elec", "gamma", "I", "U", "M_fric")
    ks, rows = couple(fmu_paths["VgaActuator"], [10] * 60, F_ref, alpha, outs)
    ref = simulate(F_ref, alpha, 0.06, h=H_REF)
    for j, (k, row) in list(enumerate(zip(ks, rows)))[2:]:
        # P_elec: the mean over the last communication step (docs/model.md, "FMU semantics"), from
        # the E_elec reported at its start: at t2 that is still the held first step's
        E_start = rows[j - 1][outs.index("E_elec")] if j == 2 else ref["E_elec"][k - 10]
        expect = [(ref["E_elec"][k] - E_start) / 1e-3 if n == "P_elec" else ref[n][k] for n in outs]
        assert list(row) == pytest.approx(expect, rel=1e-9, abs=1e-9), k * H_REF
    # E_elec against the library's own integral, to the last point
    act = Actuator()
    for k in range(590):
        act.control_step(F_ref(k * H_REF), alpha(k * H_REF), H_REF)
    assert rows[-1][outs.index("E_elec")] == pytest.approx(act.E_elec, rel=1e-9, abs=1e-9)


def test_E_elec_is_the_integral_of_P_elec(fmu_paths, fig11_reference):
    ks, rows = couple(fmu_paths["VgaActuator"], [10] * (N_FIG11 // 10), fig11_F_ref, outputs=("E_elec",))
    P = fig11_reference["P_elec"][: ks[-1] + 1]
    trap = sum(0.5 * (a + b) * H_REF for a, b in zip(P, P[1:]))  # the fine P_elec, integrated
    assert rows[-1][0] == pytest.approx(trap, rel=0.01)
    assert abs(trap) > 10.0  # not trivially zero


def test_friction_switch_and_parameters_reach_the_library(fmu_paths):
    def final_gamma(**start):  # at t = 49 ms
        _, rows = couple(fmu_paths["VgaActuator"], [10] * 50, fig11_F_ref, outputs=("gamma",), **start)
        return rows[-1][0]

    ref = simulate(fig11_F_ref, lambda t: 0.0, 0.05, h=H_REF, friction=None)
    ref_on = simulate(fig11_F_ref, lambda t: 0.0, 0.05, h=H_REF)
    assert final_gamma(friction=False) == pytest.approx(ref["gamma"][490], rel=0.01)
    assert final_gamma() == pytest.approx(ref_on["gamma"][490], rel=0.01)  # 35 % apart
    _, rows = couple(fmu_paths["VgaActuator"], [10], lambda t: F0, outputs=("F_act",), m_l=400.0,
                     start_at_equilibrium=False)
    assert rows[0][0] == pytest.approx(400.0 * 9.81)  # at gamma_start = 0: F_act = m_l g, (15)


def test_output_dependencies(fmu_paths):
    md = read_model_description(str(fmu_paths["VgaActuator"]))
    deps = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md.outputs}
    assert deps == {"F_act": ["alpha"], "P_elec": [], "E_elec": [], "gamma": [],
                    "I": [], "U": ["F_ref", "alpha"], "M_fric": [], "P_bus": [], "I_bus": [],
                    "E_spring": ["alpha"], **{n: [] for n in ("E_bus", "E_drive", "E_dump", "E_cu", "E_fric",
                                                              "E_kin", "E_mag", "W_mech", "t_bus_over")},
                    "F_min": ["alpha"], "F_max": ["alpha"], "saturated": ["F_ref", "alpha"]}
    assert md.defaultExperiment.stepSize == "0.001"


def test_state_round_trip_across_the_start_up_correction(fmu_paths):
    """Saved right after the first (held) step, the state carries the pending correction (E2)."""
    inst = Instance(fmu_paths["VgaActuator"])
    try:
        inst.set(F_ref=fig11_F_ref(0.0), alpha=0.0)
        inst.fmu.doStep(0.0, 1e-3)
        state = inst.fmu.getFMUstate()
        blob = inst.fmu.serializeFMUstate(state)

        def run():
            ys = []
            for k in range(1, 20):
                inst.set(F_ref=fig11_F_ref(k * 1e-3), alpha=0.01 * k)
                ys.append(inst.get("F_act", "E_elec", "gamma", "I"))
                inst.fmu.doStep(k * 1e-3, 1e-3)
            return ys

        first = run()
        inst.fmu.setFMUstate(state)
        again = run()
        inst.fmu.setFMUstate(inst.fmu.deSerializeFMUstate(blob))
        third = run()
        assert first == again == third
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()


# --- the library side of the coupling --------------------------------------------


def test_extrapolate_is_the_linear_continuation():
    assert extrapolate(3.0, 1.0, 0.5, 0.25) == pytest.approx(4.0)
    assert extrapolate(3.0, 3.0, 0.5, 0.25) == 3.0


class _Ramp:
    """A model that records the input it is advanced with, u0 + du * s."""

    def __init__(self):
        self.x, self.log = 0.0, []

    def advance(self, u0, H, du):
        self.x += u0 * H + 0.5 * du * H * H  # exact integral of the input
        self.log.append((u0, du, H))

    def get_state(self):
        return [self.x]

    def set_state(self, s):
        (self.x,) = s


def test_coupled_first_step_is_held_then_corrected():
    c = Coupled(_Ramp(), 1)
    u = lambda t: 2.0 + 4.0 * t  # noqa: E731
    c.step([u(0.0)], 0.1)
    assert c.model.log == [(2.0, 0.0, 0.1)]  # no slope known yet: held
    assert c.model.x == pytest.approx(0.2)
    c.step([u(0.1)], 0.3)  # variable step
    assert c.model.log[1:] == [(2.0, pytest.approx(4.0), 0.1), (pytest.approx(2.4), pytest.approx(4.0), 0.3)]
    c.step([u(0.4)], 0.2)
    exact = 2.0 * 0.6 + 2.0 * 0.6 ** 2  # integral of u from 0 to 0.6
    assert c.model.x == pytest.approx(exact)


def test_coupled_state_round_trip_keeps_the_pending_step():
    c = Coupled(_Ramp(), 1)
    c.step([1.0], 0.1)
    s = c.get_state()
    c.step([2.0], 0.1)
    x1 = c.model.x
    c2 = Coupled(_Ramp(), 1)
    c2.set_state(s)
    c2.step([2.0], 0.1)
    assert c2.model.x == x1
    e = InputExtrapolation(2)
    e.set_state(e.get_state())
    assert e.u_last is None and e.pending is None


# --- the hot path of the composite (issue 5, speed): same numbers, less work ----------


def _driven(act, n=30):
    """Advance an Actuator over n steps of 1 ms with ramped inputs; return it."""
    for k in range(n):
        act.advance(fig11_F_ref(k * 1e-3), 0.002 * k, 1e-3, 50.0, 0.002)
    return act


def test_outputs_is_evaluate_and_its_reuse_by_advance_is_exact():
    """Actuator.outputs() (what the FMU reads) equals evaluate(); the first control step of
    advance() reuses it only for the same instant and inputs, with bit-identical results."""
    a, b = _driven(Actuator(dt_control=5e-4)), _driven(Actuator(dt_control=5e-4))
    u = (fig11_F_ref(0.03), 0.06)
    y = a.outputs(*u)
    sig = b.evaluate(*u)
    assert y == tuple(sig[k] for k in ("F_act", "M_d", "gamma_ref", "M_ref", "U", "I_ref"))
    assert a._memo == (u[0], u[1], y) and b._memo is None  # kept for the next advance()
    a.advance(*u, 1e-3, 50.0, 0.002)  # reuses y: computes only the second control step's outputs
    assert a._memo is None  # the state moved on: the kept outputs are gone
    b.advance(*u, 1e-3, 50.0, 0.002)  # computes both
    assert a.get_state() == b.get_state()
    # other inputs, or a state set in between: recomputed, not reused
    a.outputs(u[0] + 100.0, u[1])
    b.advance(*u, 1e-3)
    a.advance(*u, 1e-3)
    assert a.get_state() == b.get_state()
    s = a.get_state()
    a.outputs(*u)
    a.set_state(_driven(Actuator(dt_control=5e-4), 5).get_state())
    b.set_state(a.get_state())
    a.advance(*u, 1e-3)
    b.advance(*u, 1e-3)
    assert a.get_state() == b.get_state() != s


def test_drive_substep_constants_follow_the_step_length():
    """Drive.step caches its substep constants per step length: varying steps give exactly
    what a drive without the cache (reset before every step) gives."""
    from vga_fmu.drive import Drive

    a, b = Drive(), Drive()
    for k, h in enumerate([1e-4, 3e-4, 1e-4, 2.5e-4, 1e-3, 1e-4] * 3):
        U, Md = 20.0 * math.sin(k), 30.0 * math.cos(k)
        a.step(U, Md, h)
        b._h = -1.0  # no cached step length
        b.step(U, Md, h)
    assert a.get_state() == b.get_state()
    assert abs(a.gamma_dot) > 0.0


def test_input_check_is_redone_after_every_input_change(fmu_paths):
    """The slave caches a passed input check; a later bad input is still refused, a good one
    accepted again."""
    inst = Instance(fmu_paths["VgaActuator"])
    try:
        inst.set(F_ref=F0, alpha=0.0)
        inst.get("F_act")
        inst.fmu.doStep(0.0, 1e-3)
        inst.set(alpha=1.0)  # outside [-pi/4, pi/4]
        with pytest.raises(FMICallException):
            inst.fmu.doStep(1e-3, 1e-3)
        inst.set(alpha=0.1)
        inst.fmu.doStep(1e-3, 1e-3)
        assert inst.get("gamma")[0] != 0.0
    finally:
        inst.free()
