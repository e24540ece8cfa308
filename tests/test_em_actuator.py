"""EmActuator (issue 10): the direct-drive electromagnetic baseline, (M1)-(M6)."""

import math

import pytest
from fmuhost import FmuInstance

from vga_fmu.coupling import Coupled
from vga_fmu.vehicle.em_actuator import EmActuator, EmActuatorParameters

P = EmActuatorParameters()
F0 = P.F_static


def test_holding_a_force_costs_the_copper_loss():
    """At rest holding F0 + 1000 N: I = 1000 / K_em, U = R I, P = R I^2 = 100 W, every step."""
    a = EmActuator()
    a.set_equilibrium(F0 + 1000.0)
    for _ in range(200):
        a.advance(F0 + 1000.0, 0.0, 1e-3)
    assert a.F_act() == pytest.approx(F0 + 1000.0, rel=1e-12)
    assert a.E_elec / 0.2 == pytest.approx(P.R_em * (1000.0 / P.K_em) ** 2, rel=1e-9)
    a2 = EmActuator()
    a2.set_equilibrium(F0)  # the static load costs nothing: the spring carries it
    a2.advance(F0, 0.0, 0.1)
    assert a2.E_elec == 0.0 and a2.F_act() == F0


def test_motion_against_the_force_regenerates():
    """Constant force, constant travel rate v: U = R I + K v, P = R I^2 + K v I; negative (regenerated)
    when the suspension moves against the force fast enough."""
    for v in (0.2, -0.2):
        a = EmActuator()
        a.set_equilibrium(F0 + 1000.0, v)
        for _ in range(300):
            a.advance(F0 + 1000.0, v, 1e-3)
        I = 1000.0 / P.K_em
        assert a.I == pytest.approx(I, rel=1e-6) and a.U == pytest.approx(P.R_em * I + P.K_em * v, rel=1e-6)
        E0 = a.E_elec
        a.advance(F0 + 1000.0, v, 0.1)
        assert (a.E_elec - E0) / 0.1 == pytest.approx(P.R_em * I * I + P.K_em * v * I, rel=1e-6)
    assert P.R_em * I * I + P.K_em * -0.2 * I < 0  # -100 W: regeneration credited


def test_current_loop_is_first_order_at_omega_c_and_respects_the_limits():
    """The PI's zero cancels R/L: a step of the reference gives I_ref (1 - exp(-omega_c t)) (to the
    sampling; a 3 A step, whose first voltage P_em 3 A = 38 V stays below the bus); a reference
    beyond I_max is bounded and the voltage never exceeds the limit (M2a), the bus less the drop."""
    wc = P.I_em / P.R_em
    a = EmActuator()
    for k in range(1, 6):
        a.advance(F0 + 300.0, 0.0, 1e-3)
        assert a.I == pytest.approx(3.0 * (1 - math.exp(-wc * k * 1e-3)), abs=0.075)  # 2.5 %: the sampled loop lags the continuous one
    b = EmActuator()
    Us = []
    for _ in range(100):
        b.advance(F0 + 1e5, 0.0, 1e-3)
        Us.append(b.U)
    assert b.I == pytest.approx(P.I_max_em, rel=1e-3) and max(map(abs, Us)) <= 48.0
    assert b.F_act() == pytest.approx(F0 + P.K_em * P.I_max_em, rel=1e-3)
    # moving at 0.3 m/s the back EMF takes 30 V of the bus: I = (U_bus - K v) / (R + 2 R_on + R_series)
    for _ in range(300):
        b.advance(F0 + 1e5, 0.3, 1e-3)
        Us.append(b.U)
    assert b.I == pytest.approx((48.0 - 30.0) / (1.0 + 0.009), rel=1e-6) and max(map(abs, Us)) <= 48.0


def test_the_bus_limits_the_terminal_voltage():
    """(M2a) with (B5) of the converter: at K_m = 50 N/sqrt(W) (R_em = 4 Ohm) holding 1230 N needs
    R_em 12.3 A = 49.2 V, above the 48 V bus; the voltage saturates at U_bus - (2 R_on + R_series) I,
    so the current settles where that equals R_em I: I = U_bus / (R_em + 2 R_on + R_series), by hand
    48 / (4 + 0.004 + 0.005) = 11.973 A, and the force falls short by K_em (12.3 - 11.973) A = 33 N.
    A bus of 60 V holds it; so does U_max_em below the bus bind instead (the amplifier's own rating)."""
    from vga_fmu.parameters import Bus

    p4 = EmActuatorParameters(R_em=4.0)
    a = EmActuator(p4)
    for _ in range(300):
        a.advance(F0 + 1230.0, 0.0, 1e-3)
    I_hand = 48.0 / (4.0 + 2 * 2.0e-3 + 5.0e-3)
    assert a.I == pytest.approx(I_hand, rel=1e-6) and a.U == pytest.approx(48.0 - 0.009 * I_hand, rel=1e-9)
    assert a.F_act() == pytest.approx(F0 + 100.0 * I_hand, rel=1e-9) and F0 + 1230.0 - a.F_act() > 30.0
    b = EmActuator(p4, bus=Bus(U_bus=60.0))
    for _ in range(300):
        b.advance(F0 + 1230.0, 0.0, 1e-3)
    assert b.I == pytest.approx(12.3, rel=1e-9) and b.U == pytest.approx(49.2, rel=1e-9)
    c = EmActuator(EmActuatorParameters(R_em=4.0, U_max_em=40.0), bus=Bus(U_bus=60.0))
    for _ in range(300):
        c.advance(F0 + 1230.0, 0.0, 1e-3)
    assert c.I == pytest.approx(10.0, rel=1e-6) and c.U == pytest.approx(40.0, rel=1e-12)


def test_energy_is_the_power_balance():
    """E_elec = integral of R I^2 + K v I + the change of L I^2 / 2 (independent trapezoidal sums on
    a fine grid), for a moving suspension and a varying reference."""
    a = EmActuator(dt_em=1e-5)
    h = 1e-5
    copper = mech = 0.0
    I_prev, v_prev = a.I, 0.0
    for k in range(6000):
        t = k * h
        F = F0 + 800.0 * math.sin(2 * math.pi * 3 * t)
        v = 0.3 * math.sin(2 * math.pi * 5 * t)
        dv = 0.3 * 2 * math.pi * 5 * math.cos(2 * math.pi * 5 * t)
        a.advance(F, v, h, 0.0, dv)
        v1 = v + dv * h
        copper += 0.5 * h * P.R_em * (I_prev ** 2 + a.I ** 2)
        mech += 0.5 * h * P.K_em * (v_prev * I_prev + v1 * a.I)
        I_prev, v_prev = a.I, v1
    magnetic = 0.5 * P.L_em * a.I ** 2
    assert a.E_elec == pytest.approx(copper + mech + magnetic, rel=2e-3)


def test_fmu_equals_the_library(fmu_paths):
    lib = Coupled(EmActuator(), 2)
    lib.model.set_equilibrium(F0 + 200.0, 0.0)
    with FmuInstance(fmu_paths["EmActuator"], "em", F_ref=F0 + 200.0) as fmu:
        for k in range(100):
            t = k * 1e-3
            u = (F0 + 200.0 + 500.0 * math.sin(9 * t), 0.2 * math.sin(13 * t))
            fmu.set_many(("F_ref", "travel_rate"), u)
            F, P_mean, E, I = fmu.get(["F_act", "P_elec", "E_elec", "I"])
            m = lib.model
            assert (F, E, I) == pytest.approx((m.F_act(), m.E_elec, m.I), rel=1e-12, abs=1e-12)
            E0 = m.E_elec
            fmu.fmu.doStep(t, 1e-3)
            lib.step(u, 1e-3)
            assert fmu.get(["P_elec"])[0] == pytest.approx((m.E_elec - E0) / 1e-3, rel=1e-9, abs=1e-9)
        assert lib.model.E_elec > 1.0
