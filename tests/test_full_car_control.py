"""FullCarController (issue 10): the whole car's suspension law (C1)-(C6)."""

import math

import pytest
from fmuhost import FmuInstance

from vga_fmu.coupling import Coupled
from vga_fmu.vehicle.full_car import CORNERS, FullCar, FullCarParameters
from vga_fmu.vehicle.suspension import FullCarControl

P = FullCarParameters(h_rc_f=0.0, h_rc_r=0.0, h_pc=0.0)  # roll and pitch centres at the ground
G = P.g


def moments(dF):
    """(sum F, pitch moment -sum x F, roll moment sum y F) of corner forces."""
    return (sum(dF), -sum(x * f for (x, _), f in zip(P.corners, dF)), sum(y * f for (_, y), f in zip(P.corners, dF)))


def test_each_mode_is_the_quarter_car_law_at_every_corner():
    """Heave and pitch (a = b): each corner gets the quarter car's -c_sky v and -k_level s; roll: the
    moment of those, shared equally by the axles."""
    ctl = FullCarControl(T_level=0.0)
    F0 = ctl.F_nom
    zero = (0.0,) * 4
    dF = [f - F0 for f in ctl.F_ref(0.1, 0.0, 0.0, zero)]
    assert dF == pytest.approx([-ctl.c_sky * 0.1] * 4, rel=1e-12)  # heave: -c_sky v at each corner
    dF = [f - F0 for f in ctl.F_ref(0.0, 0.0, 0.05, zero)]  # roll rate: the moment of -c_sky y_i phi' at
    Sy = sum(y * y for _, y in P.corners)  # each corner, split equally front/rear (C5)
    assert moments(dF) == pytest.approx((0.0, 0.0, -ctl.c_sky * 0.05 * Sy), abs=1e-9)
    assert dF[0] == pytest.approx(-dF[1]) and dF[0] * P.t_f == pytest.approx(dF[2] * P.t_r)
    dF = [f - F0 for f in ctl.F_ref(0.0, 0.04, 0.0, zero)]
    assert dF == pytest.approx([ctl.c_sky * 0.04 * x for x, _ in P.corners], rel=1e-12)  # -c (-x theta')
    s = 0.01  # a body travel in heave only: the levelling spring at each corner
    assert [f - F0 for f in ctl.F_ref(0.0, 0.0, 0.0, (s,) * 4)] == pytest.approx([-ctl.k_level * s] * 4)


def test_feed_forward_cancels_the_load_transfer_moments():
    ctl = FullCarControl(P)
    F0 = ctl.F_nom
    zero = (0.0,) * 4
    mh = P.m_body * P.h_cg
    Fz, My, Mx = moments([f - F0 for f in ctl.F_ref(0.0, 0.0, 0.0, zero, 0.0, 0.4 * G)])
    assert (Fz, My, Mx) == pytest.approx((0.0, 0.0, -mh * 0.4 * G), abs=1e-9)
    Fz, My, Mx = moments([f - F0 for f in ctl.F_ref(0.0, 0.0, 0.0, zero, -0.6 * G, 0.0)])
    assert (Fz, My, Mx) == pytest.approx((0.0, -mh * 0.6 * G, 0.0), abs=1e-9)  # (F7): -m h a_x cancelled
    # bounded to the VGA's range at alpha = 0
    F = ctl.F_ref(0.0, 0.0, 0.0, zero, 0.0, 5 * G)
    assert min(F) == pytest.approx(ctl.F_min) and max(F) == pytest.approx(ctl.F_max)


def test_ideal_actuators_leave_only_the_tyres_roll():
    """With F_act = F_ref, 0.5 g held: the integrals bring the travels to zero, so the body rolls only
    on its tyres: phi = m h (a_y + g phi) / K_tyres, K_tyres = k_t (t_f^2 + t_r^2) / 2."""
    car, ctl = Coupled(FullCar(P), 10), FullCarControl(P)
    h, ay = 2e-3, 0.5 * G
    for k in range(int(6.0 / h)):
        a_y = ay * min(1.0, k * h / 0.5)
        y = car.model.evaluate(*([ctl.F_nom] * 4, (0.0,) * 4), a_y=a_y) if k == 0 else y
        tr = [y[f"travel_{c}"] for c in CORNERS]
        F = ctl.F_ref(y["v_z"], y["pitch_rate"], y["roll_rate"], tr, 0.0, a_y)
        ctl.advance(y["v_z"], y["pitch_rate"], y["roll_rate"], tr, 0.0, a_y, h)
        car.step((*F, 0.0, 0.0, 0.0, 0.0, 0.0, a_y), h)
        y = car.model.evaluate(F, (0.0,) * 4, (0.0,) * 4, 0.0, a_y)
    K_tyres = P.k_t * (P.t_f ** 2 + P.t_r ** 2) / 2
    mh = P.m_body * P.h_cg
    assert y["roll"] == pytest.approx(mh * ay / (K_tyres - mh * G), rel=5e-3)  # 0.0078 rad against 0.047
    assert max(abs(y[f"travel_{c}"]) for c in CORNERS) < 1e-4


@pytest.mark.parametrize("ride_model", [False, True])
def test_advance_after_F_ref_is_the_advance_alone(ride_model):
    """advance reuses the references F_ref gave at the same inputs and state: the states and the references
    stay bit-identical to a controller that only advances, also when the inputs or the state change between
    F_ref and advance."""
    read, alone = FullCarControl(P, ride_model=ride_model), FullCarControl(P, ride_model=ride_model)

    def inputs(t, scale=1.0):
        u = (0.1 * scale * math.sin(7 * t), 0.05 * math.cos(5 * t), 0.03 * math.sin(11 * t),
             tuple(0.02 * scale * math.sin(3 * t + i) for i in range(4)), 2.0 * math.sin(t), 3.0 * math.cos(t))
        extra = dict(travel_rates=tuple(0.3 * math.cos(3 * t + i) for i in range(4)),
                     body=(0.01 * math.sin(t), 0.002 * scale, -0.003), road=tuple(0.01 * math.sin(2 * t + i)
                                                                                  for i in range(4)))
        return u, extra

    for k in range(300):
        t = k * 1e-3
        u, extra = inputs(t, 40.0 if k % 50 == 7 else 1.0)  # now and then the references saturate
        assert read.F_ref(*u, **extra) == alone.F_ref(*u, **extra)
        if k % 3 == 1:  # the host read the outputs at other inputs
            read.F_ref(*inputs(t, 40.0)[0], **extra)
        if k % 7 == 3:  # the state was set after the read
            state = [v * 1.01 + 1e-3 for v in alone.get_state()]
            read.set_state(state)
            alone.set_state(state)
        if k % 11 == 5:  # or changed directly
            read.F_Iz = alone.F_Iz = alone.F_Iz + 3.0
        read.advance(*u, 1e-3, **extra)
        alone.advance(*u, 1e-3, **extra)
        assert read.get_state() == alone.get_state()


def test_fmu_equals_the_library(fmu_paths):
    ctl = FullCarControl()
    names = ("v_z", "pitch_rate", "roll_rate") + tuple(f"travel_{c}" for c in CORNERS) + ("a_x", "a_y")
    with FmuInstance(fmu_paths["FullCarController"], "ctl") as fmu:
        for k in range(300):
            t = k * 1e-3
            u = (0.1 * math.sin(5 * t), 0.05 * math.sin(3 * t), 0.08 * math.cos(4 * t), 0.01, -0.005 + 0.01 * t,
                 0.004, 0.02 * math.sin(t), -2.0 * t, 3.0 * t)
            fmu.set_many(names, u)
            args = (*u[:3], u[3:7], u[7], u[8])
            assert fmu.get([f"F_ref_{c}" for c in CORNERS]) == pytest.approx(ctl.F_ref(*args), rel=1e-12)
            fmu.fmu.doStep(t, 1e-3)
            ctl.advance(*args, 1e-3)
        assert abs(ctl.M_Ix) > 1.0 and abs(ctl.F_Iz) > 0.1
