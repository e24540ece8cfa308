"""Skyhook law with ride-height levelling (S1)-(S3), its FMU, and the closed loop quarter car + VGA + skyhook."""

import math

import pytest
from fmuhost import FmuInstance

from vga_fmu.actuator import Actuator
from vga_fmu.coupling import Coupled
from vga_fmu.parameters import Geometry, default
from vga_fmu.vehicle.skyhook import F_range, Skyhook, skyhook_F_ref
from vga_fmu.vehicle import QuarterCar, QuarterCarParameters

F_NOM = default("m_l") * default("g")


def test_force_range_is_that_of_fig4():
    F_min, F_max = F_range(Geometry(), math.pi / 2)
    assert F_min == pytest.approx(1.1e3, rel=0.1)
    assert F_max == pytest.approx(5.7e3, rel=0.1)
    assert F_min < 350 * 9.81 < F_max


def test_skyhook_law():
    sky = Skyhook(c_sky=2000.0)
    assert sky.F_ref(0.0) == pytest.approx(350 * 9.81)
    assert sky.F_ref(0.1) == pytest.approx(350 * 9.81 - 200.0)  # body rising: pull it down
    assert sky.F_ref(-10.0) == sky.F_max and sky.F_ref(10.0) == sky.F_min
    assert skyhook_F_ref(1.0, 100.0, 1000.0, 950.0, 2000.0) == 950.0
    with pytest.raises(ValueError, match="c_sky"):
        Skyhook(c_sky=-1.0)


def test_zero_levelling_gains_give_the_plain_skyhook_law_bit_for_bit():
    """k_level = ki_level = 0: (S1) is F_nom - c_sky v_s bounded, whatever the travel and the filter."""
    import random

    rnd = random.Random(3)
    for T_level in (0.0, 0.25):
        sky = Skyhook(c_sky=2500.0, k_level=0.0, ki_level=0.0, T_level=T_level)
        for _ in range(2000):
            v, x = rnd.uniform(-1.5, 1.5), rnd.uniform(-0.1, 0.1)
            assert sky.F_ref(v, x) == skyhook_F_ref(v, 2500.0, sky.F_nom, sky.F_min, sky.F_max)
            assert sky.F_ref(v, x) == min(max(F_NOM - 2500.0 * v, sky.F_min), sky.F_max)
            sky.advance(v, x, rnd.uniform(1e-4, 2e-3))
        assert sky.F_I == 0.0


def test_levelling_filter_and_integral_are_exact():
    """(S2)-(S3) against their closed forms: the travel held (one step or many), and linear in time."""
    k, T, ki = 4000.0, 0.25, 200.0
    x0, t = 0.01, 0.8
    x_f = x0 * (1 - math.exp(-t / T))
    F_I = ki * x0 * (t - T * (1 - math.exp(-t / T)))
    for n in (1, 7, 800):
        sky = Skyhook(k_level=k, T_level=T, ki_level=ki)
        for _ in range(n):
            sky.advance(0.0, x0, t / n)
        assert sky.get_state() == pytest.approx([x_f, F_I], rel=1e-12)
        assert sky.F_ref(0.0, 123.0) == pytest.approx(F_NOM - k * x_f - F_I, rel=1e-14)  # x acts through x_f
    # a travel ramp x = d s: one step equals many
    d, h = 0.05, 0.3
    one, many = Skyhook(k_level=k, T_level=T, ki_level=ki), Skyhook(k_level=k, T_level=T, ki_level=ki)
    one.advance(0.0, 0.0, h, 0.0, d)
    for j in range(300):
        many.advance(0.0, d * j * 1e-3, 1e-3, 0.0, d)
    assert one.get_state() == pytest.approx(many.get_state(), rel=1e-10)
    assert one.x_f == pytest.approx(d * (h - T) + d * T * math.exp(-h / T), rel=1e-12)
    # unfiltered: x itself, a direct feedthrough, and the integral of the ramp
    raw = Skyhook(k_level=k, T_level=0.0, ki_level=ki)
    raw.advance(0.0, 0.0, h, 0.0, d)
    assert raw.F_I == pytest.approx(ki * d * h * h / 2, rel=1e-12)
    assert raw.F_ref(0.0, 0.02) == pytest.approx(F_NOM - k * 0.02 - raw.F_I, rel=1e-14)


def test_levelling_integral_is_bounded_and_conditional():
    sky = Skyhook(k_level=0.0, T_level=0.0, ki_level=1e4, F_level_max=500.0)
    for _ in range(1000):
        sky.advance(0.0, -0.1, 1e-3)  # body low: F_I falls, F_ref rises
    assert sky.F_I == -500.0 and sky.F_ref(0.0, -0.1) == pytest.approx(F_NOM + 500.0)
    # F_ref at its upper bound (body falling fast): the integral does not wind further in that direction
    sky = Skyhook(k_level=0.0, T_level=0.0, ki_level=1e4, F_level_max=2000.0)
    sky.set_state([0.0, -100.0])
    sky.advance(-2.0, -0.1, 1e-3)
    assert sky.F_ref(-2.0, -0.1) == sky.F_max and sky.F_I == -100.0
    sky.advance(-2.0, +0.1, 1e-3)  # but it may come back
    assert sky.F_I == pytest.approx(-99.0)
    with pytest.raises(ValueError, match="T_level"):
        Skyhook(T_level=-0.1)
    with pytest.raises(ValueError, match="k_level"):
        Skyhook(k_level=-1.0)


def test_fmu_equals_the_library(fmu_paths):
    kw = dict(c_sky=3000.0, k_level=5000.0, T_level=0.2, ki_level=400.0)
    sky = Skyhook(**kw)
    with FmuInstance(fmu_paths["Skyhook"], "sky", **kw) as fmu:
        for k in range(200):
            v, x = 0.5 * math.sin(7.0 * k * 1e-3), 0.02 + 0.03 * math.sin(3.0 * k * 1e-3)
            fmu.set_many(("v_s", "travel"), (v, x))
            assert fmu.get(["F_ref"])[0] == pytest.approx(sky.F_ref(v, x), rel=1e-12)
            fmu.fmu.doStep(k * 1e-3, 1e-3)
            sky.advance(v, x, 1e-3)  # the FMU holds its inputs over the step
        assert sky.F_I > 0.5 and sky.x_f > 0.01  # the filter and the integral really moved
    with FmuInstance(fmu_paths["Skyhook"], "sky", T_level=0.0) as fmu:  # unfiltered: travel feeds through
        fmu.set_many(("v_s", "travel"), (0.0, 0.01))
        assert fmu.get(["F_ref"])[0] == pytest.approx(F_NOM - default("k_level") * 0.01, rel=1e-12)


def test_fmu_declares_f_ref_a_feedthrough_of_v_s_and_travel(fmu_paths):
    from fmpy import read_model_description

    md = read_model_description(str(fmu_paths["Skyhook"]))
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert deps == {"F_ref": ["v_s", "travel"]}
    travel = next(v for v in md.modelVariables if v.name == "travel")
    assert travel.causality == "input" and travel.unit == "m" and float(travel.start) == 0.0


# --- closed loop, in-process, the way a master couples the three FMUs ------------


def bump(t, t0=0.05, length=0.5, speed=10.0, height=0.03):
    T = length / speed
    return height * 0.5 * (1 - math.cos(2 * math.pi * (t - t0) / T)) if t0 <= t < t0 + T else 0.0


def closed_loop(H, t_stop=0.6, active=True):
    """Gauss-Seidel at communication step H: car -> skyhook (v_s, travel) -> actuator -> car."""
    car, act, sky = Coupled(QuarterCar(), 2), Coupled(Actuator(), 2), Skyhook()
    F0 = sky.F_nom
    rows = []
    for k in range(int(round(t_stop / H))):
        t = k * H
        z_r = bump(t)
        y = car.model.evaluate(F0, z_r)  # alpha, v_s do not depend on F_act
        F_ref = sky.F_ref(y["v_s"], y["travel"]) if active else F0
        F = act.model.evaluate(F_ref, y["alpha"])["F_act"] if active else F0
        rows.append((t, car.model.evaluate(F, z_r)["a_s"], y["travel"], y["v_s"], act.model.E_elec))
        car.step((F, z_r), H)
        if active:
            act.step((F_ref, y["alpha"]), H)
            sky.advance(y["v_s"], y["travel"], H)
    return rows


@pytest.fixture(scope="module")
def loops():
    return {"1ms": closed_loop(1e-3), "0.2ms": closed_loop(2e-4), "passive": closed_loop(1e-3, active=False)}


def test_closed_loop_does_not_depend_on_the_communication_step(loops):
    fine = {round(r[0], 6): r for r in loops["0.2ms"]}
    coarse = loops["1ms"]
    a_peak = max(abs(r[1]) for r in coarse)
    worst = max(abs(r[1] - fine[round(r[0], 6)][1]) for r in coarse)
    assert worst < 0.03 * a_peak, (worst, a_peak)


def test_skyhook_damps_the_body_after_the_bump(loops):
    def rms_v_after(rows, t0=0.2):
        v = [r[3] for r in rows if r[0] >= t0]
        return math.sqrt(sum(x * x for x in v) / len(v))

    assert rms_v_after(loops["1ms"]) < 0.8 * rms_v_after(loops["passive"])
    assert loops["1ms"][-1][4] != 0.0  # the actuator took (or gave back) energy


# --- ride height: a body carried by the VGA alone (k_s = 0) ---------------------------


def held_by_the_vga(t_stop, z_s0=0.0, H=1e-3, car=None, **sky):
    """The closed loop (Gauss-Seidel at H) of a quarter car without passive spring; (t, travel, F_I) rows."""
    p = car or QuarterCarParameters(k_s=0.0)
    qc, act, law = Coupled(QuarterCar(p), 2), Coupled(Actuator(), 2), Skyhook(**sky)
    qc.model.set_state([z_s0, 0.0, 0.0, 0.0])
    rows = []
    for k in range(int(round(t_stop / H)) + 1):
        y = qc.model.evaluate(p.F_nom, 0.0)
        F_ref = law.F_ref(y["v_s"], y["travel"])
        F = act.model.evaluate(F_ref, y["alpha"])["F_act"]
        rows.append((k * H, y["travel"], law.F_I))
        qc.step((F, 0.0), H)
        act.step((F_ref, y["alpha"]), H)
        law.advance(y["v_s"], y["travel"], H)
    return rows


def test_a_body_held_by_the_vga_alone_returns_to_its_ride_height():
    """Issue 8, item 5: 10 mm off, k_s = 0. The plain skyhook law keeps it there (the force loop
    makes the VGA a force source: no stiffness); with the levelling it is within 1 mm after 3 s
    (measured: from 1.8 s on, undershoot 0.5 mm)."""
    old = held_by_the_vga(5.0, z_s0=0.01, k_level=0.0, ki_level=0.0)
    assert min(x for t, x, _ in old if t >= 4.0) > 0.009
    new = held_by_the_vga(5.0, z_s0=0.01)
    assert max(abs(x) for t, x, _ in new if t >= 3.0) < 1e-3
    assert new[int(1.0 / 1e-3)][1] > 2e-3  # a levelling band well below the body mode: no snap back


@pytest.mark.e2e  # 4 s
def test_the_levelling_integral_takes_up_a_payload():
    """The car weighs 30 kg more than the design load m_l (m_s g = 380 kg g carried by the VGA,
    whose controller assumes 350 kg): the proportional levelling alone leaves 294 N / k_level =
    74 mm of sag, the integral brings the body back to within 5 mm in 60 s (time constant about
    k_level / ki_level = 20 s, measured 3.4 mm) with F_I taking up the 294 N."""
    car = QuarterCarParameters(k_s=0.0, m_s=380.0, m_l=380.0)
    dW = (380.0 - default("m_l")) * default("g")
    rows = held_by_the_vga(60.0, car=car)
    sag_p = dW / default("k_level")
    assert rows[int(10.0 / 1e-3)][1] < -0.6 * sag_p  # still sagging at 10 s: a slow integral
    assert abs(rows[-1][1]) < 5e-3
    assert rows[-1][2] == pytest.approx(-dW, rel=0.06)

