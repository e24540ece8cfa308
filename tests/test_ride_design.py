"""The model-based ride law of FullCarController: its LQR design (vga_fmu.vehicle.ride_lqr), the
linear model that predicts it (vga_fmu.vehicle.ride_design) and the never-worse-than-passive
property of both laws on shortened runs (docs/full-vehicle.md, "Model-based ride control")."""

import math
from pathlib import Path

import numpy as np
import pytest

from vga_fmu.coupling import Coupled
from vga_fmu.vehicle import ride_design as rd
from vga_fmu.vehicle import ride_lqr
from vga_fmu.vehicle.comfort import response, weighted_rms
from vga_fmu.vehicle.full_car import CORNERS, FullCar, FullCarParameters
from vga_fmu.vehicle.roadgen import GD_N0, Iso8608Harmonics
from vga_fmu.vehicle.suspension import FullCarControl

pytestmark = pytest.mark.unit
P = FullCarParameters()


def _road_table(V, h, n, length):
    """z_r of FL, FR, RL, RR at t_k = k h, k = 0..n: seeded class C tracks (left seed 1, right 2), each rear
    wheel on its front track delayed by L / V (flat before), as the scenarios' roads; numpy sums of (G1)."""
    t = np.arange(n + 1) * h
    delay = P.wheelbase / V
    out = []
    for seed in (1, 2):
        tr = Iso8608Harmonics(GD_N0["C"], length, seed)
        a, om, ph = (np.array(c) for c in zip(*tr.terms))

        def z(x):
            return np.array([np.sum(a * np.cos(om * xx + ph)) for xx in x])

        out.append((z(V * t), np.where(t > delay, z(V * np.maximum(t - delay, 0.0)), 0.0)))
    (fl, rl), (fr, rr) = out
    return np.stack([fl, fr, rl, rr], axis=1)


def test_wk_state_space_is_the_standards_weighting():
    """The design's Wk (without the 100 Hz band limit) against the analogue Wk of comfort.response."""
    A, B, C = (np.array(m) for m in ride_lqr.wk_state_space())
    f = np.array([0.5, 1.0, 2.0, 4.0, 6.3, 10.0, 20.0])
    H = np.array([C @ np.linalg.solve(2j * math.pi * x * np.eye(6) - A, B) for x in f])
    assert np.abs(H) == pytest.approx(np.abs(response(f)), rel=2.5e-3)  # the 100 Hz low pass: 0.2 % at 20 Hz


def test_lqr_solves_its_riccati_equation_and_stabilises():
    """The pure-Python design (doubling algorithm) on the exchange's model (L5) satisfies the DARE; its
    closed loop is stable; the same parameters give the same gains; the numpy twin agrees."""
    h = 1e-3
    A, B, _, _ = ride_lqr.design_matrices(P, 200.0, 0.01, 0.17, 1.7)
    Phi0, _ = (np.array(m) for m in ride_lqr.expm_with_input(A, B, h))
    # the matrix exponential against its own definition: d/dh e^(A h) = A e^(A h) (central difference)
    Pp, _ = (np.array(m) for m in ride_lqr.expm_with_input(A, B, h * 1.001))
    Pm, _ = (np.array(m) for m in ride_lqr.expm_with_input(A, B, h * 0.999))
    assert np.abs((Pp - Pm) / (0.002 * h) - np.array(A) @ Phi0).max() < 1e-4 * np.abs(np.array(A) @ Phi0).max()
    Phi, Gam = (np.array(m) for m in ride_lqr.delayed_model(P, 200.0, h))
    Qd, Rd = (np.array(m) for m in ride_lqr.delayed_cost(P, 0.01, 0.17, 1.7, h))
    Pd = np.array(ride_lqr.dare_sda(Phi.tolist(), Gam.tolist(), Qd.tolist(), Rd.tolist()))
    G = Rd + Gam.T @ Pd @ Gam
    resid = Phi.T @ Pd @ Phi - Phi.T @ Pd @ Gam @ np.linalg.solve(G, Gam.T @ Pd @ Phi) + Qd - Pd
    assert np.linalg.norm(resid) < 1e-8 * np.linalg.norm(Pd)
    K = np.linalg.solve(G, Gam.T @ Pd @ Phi)
    assert np.max(np.abs(np.linalg.eigvals(Phi - Gam @ K))) < 1.0
    K1, res1 = ride_lqr.lqr(P, 200.0, 0.01, 0.17, 1.7, dt_design=h)
    K2, _ = ride_lqr.lqr(P, 200.0, 0.01, 0.17, 1.7, dt_design=h)
    assert K1 == K2 and res1 < 0.05  # reproducible; the projection drops less than 5 %
    Kn = rd.gains_delayed(P, 200.0, 0.01, 0.17, 1.7)
    assert np.abs(np.array(K1) - Kn).max() < 1e-6 * np.abs(Kn).max()


def test_exchange_model_is_one_step_behind():
    """(L5): the car's state at t_k+1 does not see F_ref,k (the force it feels over the step is the ramp
    through F_a,k-1 and F_a,k); the actuator's force does, and the ramp's slope makes the car's step
    depend on F_a,k-1."""
    Phi, Gam = (np.array(m) for m in ride_lqr.delayed_model(P, 200.0, 1e-3))
    assert np.abs(Gam[:14]).max() == 0.0
    a = math.exp(-2 * math.pi * 200.0 * 1e-3)
    b = 1.0 - (1.0 - a) / (2 * math.pi * 200.0 * 1e-3)
    F0 = P.m_l * P.g
    # F_a,k+1 = a F_a,k + (1 - a) u_k + b (u_k - u_k-1): (C9), the controller's copy of the force loop
    assert np.diag(Gam[18:22]) == pytest.approx([F0 * (1.0 - a + b)] * 4, rel=1e-9)
    assert np.diag(Phi[18:22, 26:30]) == pytest.approx([-F0 * b] * 4, rel=1e-9)
    assert np.diag(Phi[18:22, 18:22]) == pytest.approx([a] * 4, rel=1e-9)
    assert np.abs(Phi[7:14, 22:26]).max() > 0.0
    assert np.diag(Gam[26:30]) == pytest.approx([1.0] * 4)


@pytest.mark.e2e
def test_design_without_the_exchange_delay_limit_cycles():
    """The design before (L5) (the LQR on the force loop alone, no exchange delay) is unstable in the
    master's loop (D5) at 50 km/h, at a few hundred Hz (the co-simulation's limit cycle); the design on
    (L5) is stable at every map speed."""
    car = rd.CarModel(P)
    w_s, w_t, _ = rd.design_weights(200.0, 0.01, 50.0)
    Kc = rd.gains_continuous(P, 200.0, 0.01, w_s, w_t, 50.0 / 3.6)
    K_old = np.hstack([Kc[:, :19], np.zeros((4, 8)), Kc[:, 19:]])  # no gains on F_m,prev, u_prev
    ev = np.linalg.eigvals(rd.DelayedPredictor(car, K_old, 200.0, n_freq=2).A)
    k = np.argmax(np.abs(ev))
    assert abs(ev[k]) > 1.0 and abs(np.angle(ev[k])) / (2 * math.pi * 1e-3) > 150.0
    for v in rd.DESIGN_SPEEDS_KMH:
        w_s, w_t, r_s = rd.design_weights(200.0, 0.01, v)
        K, _ = ride_lqr.lqr(P, 200.0, 0.01, w_s, w_t, v / 3.6, r_s_rear=r_s)
        assert rd.DelayedPredictor(car, np.array(K), 200.0, n_freq=2).spectral_radius() < 1.0


def test_gains_follow_the_cars_parameters():
    heavy = FullCarParameters(m_body=1600.0, m_l=400.0)
    K0, _ = ride_lqr.lqr(P, 200.0, 0.01, 0.17, 1.7)
    K1, _ = ride_lqr.lqr(heavy, 200.0, 0.01, 0.17, 1.7)
    assert max(abs(a - b) for ra, rb in zip(K0, K1) for a, b in zip(ra, rb)) > 0.01 * max(abs(a) for r in K0 for a in r)
    assert FullCarControl(heavy, ride_model=True, f_act_ride=200.0, rho_ride=0.01, w_s_ride=0.17,
                          w_t_ride=1.7).K == K1
    with pytest.raises(ValueError, match="rho_ride"):
        FullCarControl(ride_model=True, rho_ride=-1.0)


def test_linear_model_of_the_passive_car_against_its_simulation():
    """Independent references: the passive car's Wk RMS and front travel RMS from the frequency response
    against the time-domain FullCar on a seeded class C road (80 km/h, 30 s)."""
    pred = rd.Predictor(rd.CarModel(P), None, 200.0).mean_squares(80.0 / 3.6, GD_N0["C"])
    V, h, T = 80.0 / 3.6, 1e-3, 20.0
    n = int(T / h)
    Z = _road_table(V, h, n, 500.0)
    car = Coupled(FullCar(P), 10)
    F0 = (P.F_nom,) * 4
    a, s = [], []
    for k in range(n):
        z0, z1 = tuple(Z[k]), tuple(Z[k + 1])
        dz = tuple((b - c) / h for b, c in zip(z1, z0))
        car.model.advance(*F0, *z0, 0.0, 0.0, h, *(0.0,) * 4, *dz, 0.0, 0.0)
        y = car.model.evaluate(F0, z1, dz)
        a.append(y["a_seat"])
        s.append(y["travel_FL"])
    start = int(3.0 / h)
    wk = weighted_rms(np.array(a), h, start)
    assert wk == pytest.approx(math.sqrt(pred["a_seat_wk"][0]), rel=0.10)
    assert float(np.sqrt(np.mean(np.array(s[start:]) ** 2))) == pytest.approx(math.sqrt(pred["travel"][0]), rel=0.10)


def _closed_loop_run(speed_kmh, T=7.0, h=1e-3, f_act=200.0, **law):
    """Passive car and the car under FullCarControl(**law) as the master exchanges them (Gauss-Seidel,
    inputs continued linearly, (E1)): at t_k the controller reads the car, the actuator takes F_ref,k
    continued from F_ref,k-1 through a first-order force loop at f_act (20 explicit midpoint substeps)
    and the car the actuator's force at t_k continued from t_k-1. Seeded class C tracks; returns
    (passive, active) dicts of seat Wk RMS, travel and tyre-load RMS per corner from 2 s on."""
    V = speed_kmh / 3.6
    n = int(T / h)
    Z = _road_table(V, h, n, 300.0)

    cars = [FullCar(P), FullCar(P)]
    ctl = FullCarControl(P, **law)
    F_act, F_act_prev = [P.F_nom] * 4, [P.F_nom] * 4
    F_ref_prev = [P.F_nom] * 4
    wa, m = 2 * math.pi * f_act, 20
    rec = [{"a": [], "s": [], "t": []} for _ in cars]
    for k in range(n):
        z0, z1 = tuple(Z[k]), tuple(Z[k + 1])
        dz = tuple((b - c) / h for b, c in zip(z1, z0))
        y = cars[1].evaluate(F_act, z0, dz)
        tr = [y[f"travel_{c}"] for c in CORNERS]
        rates = [y[f"travel_rate_{c}"] for c in CORNERS]
        body = (y["z"], y["pitch"], y["roll"])
        F = ctl.F_ref(y["v_z"], y["pitch_rate"], y["roll_rate"], tr, 0.0, 0.0, rates, body, z0)
        ctl.advance(y["v_z"], y["pitch_rate"], y["roll_rate"], tr, 0.0, 0.0, h, rates, body, z0)
        F_new = []
        for Fa, Fr, Fp in zip(F_act, F, F_ref_prev):
            dFr = (Fr - Fp) / h
            for j in range(m):
                t0 = j * h / m
                f_mid = Fa + 0.5 * h / m * wa * (Fr + dFr * t0 - Fa)
                Fa = Fa + h / m * wa * (Fr + dFr * (t0 + 0.5 * h / m) - f_mid)
            F_new.append(Fa)
        dF = [(a - b) / h for a, b in zip(F_act, F_act_prev)]
        for car, Fa0, dFa, Fa1, r in ((cars[0], [P.F_nom] * 4, [0.0] * 4, [P.F_nom] * 4, rec[0]),
                                      (cars[1], F_act, dF, F_new, rec[1])):
            car.advance(*Fa0, *z0, 0.0, 0.0, h, *dFa, *dz, 0.0, 0.0)
            yy = car.evaluate(Fa1, z1, dz)  # the outputs at t_k+1 with the input set there
            r["a"].append(yy["a_seat"])
            r["s"].append([yy[f"travel_{c}"] for c in CORNERS])
            r["t"].append([yy[f"F_tyre_dyn_{c}"] for c in CORNERS])
        F_act_prev, F_act, F_ref_prev = F_act, F_new, F
    i0 = int(2.0 / h)
    out = []
    for r in rec:
        out.append({"wk": weighted_rms(np.array(r["a"]), h, i0),
                    "travel": np.sqrt(np.mean(np.array(r["s"][i0:]) ** 2, axis=0)),
                    "tyre": np.sqrt(np.mean(np.array(r["t"][i0:]) ** 2, axis=0))})
    return out


@pytest.mark.parametrize("speed_kmh", [50.0, 80.0])
def test_model_law_is_never_worse_than_passive_on_a_short_run(speed_kmh):
    """The model mode designed for the speed (the EM car's f_act and rho) on 5 s of class C with a 200 Hz
    force loop, exchanged as the master does: seat Wk at least 15 % better and within 5 % of the ratio
    the linear model (D5) predicts, no corner's travel or tyre-load RMS above the passive car's."""
    w_s, w_t, r_s = rd.design_weights(200.0, 0.01, speed_kmh)
    passive, active = _closed_loop_run(speed_kmh, ride_model=True, w_s_ride=w_s, w_t_ride=w_t,
                                       r_s_rear_ride=r_s, speed_ride=speed_kmh / 3.6)
    K, _ = ride_lqr.lqr(P, 200.0, 0.01, w_s, w_t, speed_kmh / 3.6, r_s_rear=r_s)
    predicted = rd.predict(P, K, 200.0, (speed_kmh,))[speed_kmh]["seat_wk"]
    assert active["wk"] < 0.85 * passive["wk"]
    assert active["wk"] / passive["wk"] == pytest.approx(predicted, rel=0.05)
    assert np.all(active["travel"] <= passive["travel"])
    assert np.all(active["tyre"] <= passive["tyre"])


def test_attitude_by_integral_alone_improves_the_ride_band():
    """The linear model: the former attitude stiffness (20 kN/m) costs seat Wk at 50 km/h; the default
    (k_att = 0, attitude by the feed-forward and the integral below 0.3 Hz) improves on the passive car
    at every map speed."""
    old = rd.predict(P, None, 200.0, extra=rd.skyhook_law(FullCarControl(P, k_att=20e3)))
    new = rd.predict(P, None, 200.0, extra=rd.skyhook_law(FullCarControl(P)))
    assert old[50.0]["seat_wk"] > 1.0
    for v in rd.DESIGN_SPEEDS_KMH:
        assert new[v]["seat_wk"] < min(1.0, old[v]["seat_wk"])
        assert new[v]["travel"] < 1.0


def test_default_weights_are_the_designs():
    """The FullCarController's default w_s_ride, w_t_ride, r_s_rear_ride are design_weights for its
    default f_act_ride, rho_ride and speed_ride (the EM car at 80 km/h): not typed in by hand."""
    from vga_fmu.parameters import default

    w = rd.design_weights(default("f_act_ride"), default("rho_ride"), 3.6 * default("speed_ride"))
    assert (default("w_s_ride"), default("w_t_ride"), default("r_s_rear_ride")) == pytest.approx(w, rel=1e-3)


def test_skyhook_gain_is_scheduled_on_the_speed():
    """The skyhook gain keeps the linear model's travel and tyre load within the passive car's (beta =
    0.998) where it can, and is lower the slower the car (the wheelbase filter); the shipped ride
    scenario's c_sky is the design for its 80 km/h, and the map's point function sets the design for
    each point's speed."""
    import yaml

    from vga_fmu.parameters import default
    from vga_fmu.sweep.points import _ride_overrides, road_scenario

    c = {v: rd.skyhook_gain(v) for v in rd.DESIGN_SPEEDS_KMH}
    assert c[50.0] < c[80.0] <= c[120.0] <= default("c_sky")
    car = rd.CarModel(P)
    for v in (80.0, 120.0):
        a = rd.Predictor(car, None, rd.SKYHOOK_F_ACT).mean_squares(v / 3.6)
        b = rd.Predictor(car, rd.skyhook_law(FullCarControl(P, c_sky=c[v])), rd.SKYHOOK_F_ACT).mean_squares(v / 3.6)
        assert np.max(np.sqrt(b["F_tyre"] / a["F_tyre"])) <= 0.998 + 1e-3
        assert np.sqrt(b["a_seat_wk"][0] / a["a_seat_wk"][0]) < 1.0
    scen = Path(__file__).resolve().parents[1] / "scenarios" / "full_car_iso8608_C.yaml"
    doc = yaml.safe_load(scen.read_text())
    assert doc["components"]["ctl"]["parameters"]["c_sky"] == c[80.0]
    doc, ov = road_scenario({"road.class": "C", "road.speed_kmh": 50}, str(scen))
    assert _ride_overrides(doc, {"road.speed_kmh": 50}, ov)["ctl.c_sky"] == c[50.0]


def test_rear_travel_share_weighs_only_the_rear_travels():
    """r_s_rear scales the rear corners' travel terms of (L2) and nothing else; 1 is the equal weight."""
    _, _, Cw = ride_lqr.wk_state_space()
    n = ride_lqr.N_X
    Q1 = np.array(ride_lqr.ride_weights(P, n, 30, Cw, 0.2, 2.0, 1e-3))
    Qe = np.array(ride_lqr.ride_weights(P, n, 30, Cw, 0.2, 2.0, 1e-3, 1.0))
    assert np.array_equal(Q1, Qe)
    Q0 = np.array(ride_lqr.ride_weights(P, n, 30, Cw, 0.2, 2.0, 1e-3, 0.0))
    Qf = np.array(ride_lqr.ride_weights(P, n, 30, Cw, 0.0, 2.0, 1e-3))
    # no rear travel weight: Q1 minus Q0 is the rear corners' travel terms, w_s (s_i / 0.01)^2 h each
    rear = np.zeros((n, n))
    for i in (2, 3):
        x, y = P.corners[i]
        s = np.zeros(n)
        s[:3] = [1.0, -x, y]
        s[3 + i] = -1.0
        rear += 0.2 / 0.01 ** 2 * 1e-3 * np.outer(s, s)
    assert np.allclose(Q1 - Q0, rear, rtol=1e-12, atol=1e-12)
    assert not np.allclose(Q0, Qf)  # the front travels still weigh
    with pytest.raises(ValueError, match="r_s_rear"):
        ride_lqr.lqr(P, 200.0, 0.01, 0.2, 2.0, r_s_rear=-1.0)


@pytest.mark.e2e
def test_the_design_meets_the_em_cars_targets_at_class_c():
    """The EM car's design (f_act 200 Hz, rho 0.01) within 0.95 of the passive car's travel and tyre
    load: at least 20 % better seat Wk at 50 km/h (the rear travels weighed at 0.3 of the front's) and
    30 % at 80 km/h, on the linear model of the master's loop."""
    for v, bound in ((50.0, 0.80), (80.0, 0.70)):
        d = rd.design(P, 200.0, 0.01, v, final=False)
        r = d.predicted[v]
        assert r["seat_wk"] <= bound and r["travel"] <= 0.95 and r["tyre"] <= 0.95, (v, r)
    assert rd.design_weights(200.0, 0.01, 50.0)[2] == 0.3


def _doc_section(title_start, next_start):
    text = (Path(__file__).resolve().parents[1] / "docs" / "ride-control.md").read_text()
    return text[text.index(title_start):text.index(next_start)]


def design_table_rows():
    """docs/ride-control.md, section 2: the predicted table's rows as (f_act, rho, speed, cells)."""
    rows = []
    for line in _doc_section("## 2. The model-based law", "## 3.").splitlines():
        if line.startswith("| EM (") or line.startswith("| VGA ("):
            cells = [c.strip() for c in line.strip("|").split("|")]
            f_act, rho = (float(x) for x in cells[0].split("(")[1].rstrip(")").replace("Hz", "").split(","))
            rows.append((f_act, rho, float(cells[1]), cells))
    return rows


@pytest.mark.e2e
def test_the_docs_design_table_is_the_design():
    """Every row of the predicted table (docs/ride-control.md, section 2) is what design() gives now."""
    rows = design_table_rows()
    assert len(rows) == 6
    for f_act, rho, v, cells in rows:
        d = rd.design(P, f_act, rho, v)
        r = d.predicted[v]
        w_s, w_t, r_s = (float(x) for x in cells[2].split(","))
        assert (w_s, w_t, r_s) == pytest.approx((d.w_s, d.w_t, d.r_s_rear), rel=5e-4), cells
        for cell, k in zip(cells[3:6], ("seat_wk", "travel", "tyre")):
            assert float(cell) == pytest.approx(r[k], abs=5e-4), (cells, k)
        assert float(cells[6]) == pytest.approx(r["force_rms_C"], abs=0.5), cells
