"""Bus power (vga_fmu.converter, (B1)-(B4)), the energy audit (A1) of both actuators, the VGA's hold
(H1)-(H2) and the motor-constant rescaling: against hand-computed losses, independent integrals
and direct runs (docs/full-vehicle.md, "Bus power", "Energy audit", "The VGA's hold")."""

import math

import pytest

from fmuhost import FmuInstance
from vga_fmu.actuator import Actuator
from vga_fmu import energy
from vga_fmu.converter import Converter
from vga_fmu.coupling import Coupled
from vga_fmu.kinematics import potential_energy
from vga_fmu.parameters import Bus, Hold
from vga_fmu.vehicle.em_actuator import EmActuator, EmActuatorParameters

F0 = 350 * 9.81


def test_converter_losses_and_regeneration_by_hand():
    p = Bus()
    c = Converter(p)
    I = 20.0
    hand = p.P_idle + (2 * p.R_on + p.R_series) * I * I + p.U_bus * p.f_sw * p.t_sw * I  # (B1)
    assert c.loss_power(I) == pytest.approx(hand, rel=1e-14)
    # the same with the shipped values by hand: 1 W idle, (4 + 5) mOhm x 400 A2 = 3.6 W conduction
    # (1.6 W switches, 2.0 W shunt, board and cable), 48 V x 20 kHz x 100 ns x 20 A = 1.92 W switching
    assert hand == pytest.approx(1.0 + 3.6 + 1.92, rel=1e-12)
    # (B5): the bridge at full duty gives the bus less the drop of switches and series resistance
    assert c.U_limit(I) == pytest.approx(48.0 - 0.009 * 20.0, rel=1e-14) and c.U_limit(-I) == c.U_limit(I)
    assert c.loss_power(-I) == c.loss_power(I)  # generating costs the same losses
    assert c.loss_power(0.0) == p.P_idle
    c.sample(1.0, I, I, 1e-3)  # 1000 W at the terminals for 1 ms
    assert c.E_bus == pytest.approx(1.0 + hand * 1e-3, rel=1e-14) and c.E_loss == pytest.approx(hand * 1e-3)
    # generating: the regenerative drive returns the terminal power less its losses ...
    r, n = Converter(p, True), Converter(p, False)
    for d in (r, n):
        d.sample(-1.0, -I, -I, 1e-3)
    assert r.E_bus == pytest.approx(-1.0 + hand * 1e-3) and r.E_dump == 0.0
    # ... the non-regenerative one takes nothing and dissipates it
    assert n.E_bus == 0.0 and n.E_dump == pytest.approx(1.0 - hand * 1e-3)
    # (B4): above U_bus I_bus_max the time is counted, below it not
    big = Converter(p)
    big.sample(p.U_bus * p.I_bus_max * 1.1e-3, 40.0, 40.0, 1e-3)
    big.sample(0.1e-3, 1.0, 1.0, 1e-3)
    assert big.t_over == pytest.approx(1e-3)


def _fig11(act, n=300, H=1e-3):
    """The Fig. 11 force reference with a 2 Hz wishbone motion, coupled at H; returns alpha(t)."""
    c = Coupled(act, 2)
    alpha = lambda t: 0.1 * math.sin(2 * math.pi * 2 * t)  # noqa: E731
    for k in range(n):
        t = k * H
        c.step((F0 + 200 * math.sin(2 * math.pi * 10 * t), alpha(t)), H)
    return alpha(n * H)


def test_vga_audit_closes_and_bus_adds_the_drive_losses():
    act = Actuator()
    V0 = potential_energy(0.0, act.drive.gamma, act.geometry)
    e = act.energies(_fig11(act))
    terms = e["E_cu"] + e["E_fric"] + e["E_kin"] + e["E_mag"] + (e["E_spring"] - V0) + e["W_mech"]
    assert abs(e["E_elec"] - terms) < 1e-3 * e["E_elec"]  # independent integrals agree
    assert e["E_bus"] == pytest.approx(e["E_elec"] + e["E_drive"] + e["E_dump"], rel=1e-12)
    assert e["E_fric"] > 0 and e["E_cu"] > 0 and e["E_drive"] > 0 and e["W_mech"] != 0
    # copper: the drive's exact integral against R I^2 sampled finely
    fine = Actuator(dt_control=1e-5, dt_max=1e-5)
    _fig11(fine)
    assert fine.drive.E_cu == pytest.approx(e["E_cu"], rel=0.02)
    # non-regenerative: never below the regenerative bus energy, the difference dumped
    nr = Actuator(regenerative=False)
    en = nr.energies(_fig11(nr))
    assert en["E_bus"] == pytest.approx(e["E_bus"] + en["E_dump"], rel=1e-9) and en["E_dump"] > 0


def test_em_audit_closes():
    em = EmActuator()
    c = Coupled(em, 2)
    for k in range(500):
        t = k * 1e-3
        v = 0.3 * math.sin(2 * math.pi * 5 * t)
        c.step((F0 - 3000.0 * v + 500 * math.sin(2 * math.pi * 3 * t), v), 1e-3)  # a damper and more
    e = em.energies()
    assert abs(e["E_elec"] - (e["E_cu"] + e["W_mech"] + e["E_mag"])) < 1e-4 * e["E_cu"]
    assert e["E_bus"] == pytest.approx(e["E_elec"] + e["E_drive"], rel=1e-12)
    assert e["W_mech"] < 0 < e["E_cu"]  # it damps, taking work from the suspension


def _hold_run(hold, seconds=4.0):
    """F_ref ramped by 1.2 kN over 1 s at alpha = 0 from the equilibrium at F0 (the corner's load
    transfer): (P_elec, P_bus) over the last 2 s, the current and the force error at the end."""
    a = Actuator(hold=hold)
    a.set_equilibrium(F0, 0.0)
    c = Coupled(a, 2)
    Fr = lambda t: F0 + 1200 * min(max(t - 0.1, 0.0), 1.0)  # noqa: E731
    n = int(round(seconds / 1e-3))
    for k in range(n):
        if k == n // 2:
            E0, B0 = a.E_elec, a.converter.E_bus
        c.step((Fr(k * 1e-3), 0.0), 1e-3)
    T = (n - n // 2) * 1e-3
    return ((a.E_elec - E0) / T, (a.converter.E_bus - B0) / T, a.drive.I,
            Fr(n * 1e-3) - a.outputs(Fr(n * 1e-3), 0.0)[0])


def test_hold_needs_no_current_where_stiction_holds():
    P_off, _, I_off, _ = _hold_run(None)
    P_on, B_on, I_on, err = _hold_run(Hold())
    assert P_off > 1.0 and abs(I_off) > 3.0  # the angle integral presses the motor against stiction
    assert abs(P_on) < 1e-6 and abs(I_on) < 1e-6  # held by the reductor's stiction alone
    assert B_on == pytest.approx(Bus().P_idle, rel=1e-6)  # what remains at the bus: the idle loss
    assert abs(err) <= Hold().F_hold


def test_hold_off_is_the_paper_cascade():
    """With the hold off (the default) the Fig. 11 run is bit for bit the one without the option."""
    a, b = Actuator(), Actuator(hold=None)
    _fig11(a, 100)
    _fig11(b, 100)
    assert a.get_state() == b.get_state()
    h = Actuator(hold=Hold(F_hold=0.0))  # a zero band never holds a moving arm
    _fig11(h, 100)
    assert h.get_state()[:10] == a.get_state()[:10]


def test_motor_constant_rescaling_matches_a_direct_run():
    """At a fixed K_em the current is the same and only the copper loss scales as 1/K_m^2."""
    def run(R):
        p = EmActuatorParameters(R_em=R, I_em=R * 2 * math.pi * 200.0)  # the loop's zero cancels R/L
        em = EmActuator(p)
        em.set_equilibrium(F0)
        c = Coupled(em, 2)
        for k in range(400):
            t = k * 1e-3
            c.step((F0 + 1200 * min(t / 0.2, 1.0) + 300 * math.sin(2 * math.pi * 2 * t), 0.0), 1e-3)
        e = em.energies()
        return {"bus": e["E_bus"], "copper": e["E_cu"]}

    ref, other = run(1.0), run(0.25)  # K_m = 100 and 200 N/sqrt(W)
    assert energy.bus_at(ref, 100.0, 200.0) == pytest.approx(other["bus"], rel=0.01)
    assert energy.break_even(ref, 100.0, other["bus"]) == pytest.approx(200.0, rel=0.01)
    assert energy.break_even({"bus": 5.0, "copper": 1.0}, 100.0, 3.0) == math.inf


def test_fmus_report_bus_power_as_the_step_mean(fmu_paths):
    for name, start, inputs in (("VgaActuator", {}, {"F_ref": F0 + 300.0, "alpha": 0.02}),
                                ("EmActuator", {}, {"F_ref": F0 + 300.0, "travel_rate": 0.1})):
        with FmuInstance(fmu_paths[name], **start) as f:
            for k, v in inputs.items():
                f.set(k, v)
            B = [f.get(["E_bus"])[0]]
            for k in range(5):
                f.fmu.doStep(k * 1e-3, 1e-3)
                B.append(f.get(["E_bus"])[0])
            P_bus, I_bus, E_elec, E_drive = f.get(["P_bus", "I_bus", "E_elec", "E_drive"])
            assert P_bus == pytest.approx((B[-1] - B[-2]) / 1e-3, rel=1e-9)
            assert I_bus == pytest.approx(P_bus / 48.0, rel=1e-12)
            assert B[-1] == pytest.approx(E_elec + E_drive, rel=1e-9) and E_drive > 0
    # the switch reaches the library: a non-regenerative VGA never gets energy back
    with FmuInstance(fmu_paths["VgaActuator"], regenerative=False, hold=True) as f:
        f.set("F_ref", F0)
        for k in range(20):
            f.set("alpha", 0.05 * math.sin(k / 3))
            f.fmu.doStep(k * 1e-3, 1e-3)
        assert f.get(["E_dump"])[0] >= 0.0 and f.get(["E_bus"])[0] >= 0.0


def test_fmu_hold_switch_equals_the_library(fmu_paths):
    """VgaActuator with hold = true: the library's hold, to rounding; the terminal power in the hold ~0."""
    Fr = lambda t: F0 + 1200 * min(t / 0.3, 1.0)  # noqa: E731
    lib = Actuator(hold=Hold())
    lib.set_equilibrium(F0, 0.0)
    c = Coupled(lib, 2)
    with FmuInstance(fmu_paths["VgaActuator"], hold=True, F_ref=F0) as f:
        for k in range(1200):
            t = k * 1e-3
            f.set("F_ref", Fr(t))
            f.fmu.doStep(t, 1e-3)
            c.step((Fr(t), 0.0), 1e-3)
        E_elec, P_elec, P_bus = f.get(["E_elec", "P_elec", "P_bus"])
    assert E_elec == pytest.approx(lib.E_elec, rel=1e-9)
    assert abs(P_elec) < 1e-6 and P_bus == pytest.approx(Bus().P_idle, rel=1e-6)
