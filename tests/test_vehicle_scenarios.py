"""The quarter-car scenarios (passive versus VGA-skyhook) and the metrics they use:
rms_wk, delta, mean_rate, divide_by, unit."""

import math
from pathlib import Path

import numpy as np
import pytest

from vga_fmu.vehicle.comfort import weight
from vga_fmu.cosim import ScenarioError, load_scenario, run_scenario
from vga_fmu.parameters import default

ROOT = Path(__file__).resolve().parent.parent
ISO = ROOT / "scenarios" / "quarter_car_iso8608_C.yaml"
BUMP = ROOT / "scenarios" / "quarter_car_bump.yaml"


def _skyhook(summary, interval=1e-3, stop=4.0):
    """A one-component scenario with closed forms: F_ref = m_l g - c_sky v_s (unbounded here; the
    travel stays at its start value 0, so the levelling (S2)-(S3) adds nothing)."""
    return {
        "components": {"sky": {"fmu": "Skyhook", "parameters": {"c_sky": 1000.0}, "unconnected": ["travel"]}},
        "inputs": {"sky.v_s": {"sine": {"amplitude": 0.1, "frequency": 5.0}}},
        "simulation": {"stop_time": stop, "step": interval},
        "record": {"interval": interval, "variables": ["sky.v_s", "sky.F_ref"]},
        "summary": summary,
    }


def test_metric_kinds_against_closed_forms():
    res = run_scenario(_skyhook({
        "wk": {"rms_wk": "sky.v_s", "from": 2.0},
        "wk_pair": {"rms_wk": ["sky.F_ref", "sky.v_s"], "from": 2.0},
        "change": {"delta": "sky.F_ref", "from": 0.0, "to": 0.05},
        "rate": {"mean_rate": "sky.F_ref", "from": 0.0, "to": 0.05},
        "ratio": {"rms": "sky.v_s", "divide_by": "2 * sky.c_sky / (1 + 1)", "unit": "s/kg"},
        "ratio_num": {"max": "sky.F_ref", "divide_by": 3433.5},
    }), backend="direct")
    m, d = res.metrics, res.summary["metric_definitions"]
    t, v = res["time"], res["sky.v_s"]
    # Wk of a 5 Hz sine once settled: 0.1 / sqrt 2 times |Wk(5 Hz)| = 1.0388 (ISO 2631-1 Table 3: 1.039)
    assert m["wk"] == pytest.approx(0.1 / math.sqrt(2) * 1.0388, rel=2e-3)
    y = weight(res["sky.F_ref"] - v, 1e-3)[t >= 2.0 - 1e-9][:-1]  # the filter runs from t = 0
    assert m["wk_pair"] == pytest.approx(math.sqrt(np.mean(y * y)), rel=1e-12)
    F = default("m_l") * default("g") - 1000.0 * 0.1 * np.sin(2 * math.pi * 5.0 * np.array([0.0, 0.05]))
    assert m["change"] == pytest.approx(F[1] - F[0], rel=1e-9)
    assert m["rate"] == pytest.approx((F[1] - F[0]) / 0.05, rel=1e-9)
    assert d["rate"]["unit"] == "N/s" and d["change"]["unit"] == "N"
    assert m["ratio"] == pytest.approx(math.sqrt(np.mean(v[:-1] ** 2)) / 1000.0, rel=1e-12)
    assert d["ratio"]["unit"] == "s/kg" and d["ratio"]["divisor"] == 1000.0
    assert m["ratio_num"] == pytest.approx((3433.5 + 100.0) / 3433.5, rel=1e-6)
    assert d["ratio_num"]["unit"] is None and "ISO 2631-1 Wk" in d["wk"]["weighting"]


@pytest.mark.parametrize("summary, interval, where, text", [
    ({"x": {"rms_wk": "sky.v_s"}}, 5e-3, "summary.x.rms_wk", "does not resolve the Wk band limit"),
    ({"x": {"rms": "sky.v_s", "divide_by": "car.m_s"}}, 1e-3, "summary.x.divide_by", "unknown component 'car'"),
    ({"x": {"rms": "sky.v_s", "divide_by": "sky.v_s"}}, 1e-3, "summary.x.divide_by", "not a Real parameter"),
    ({"x": {"rms": "sky.v_s", "divide_by": "sky.c_sky -"}}, 1e-3, "summary.x.divide_by", "cannot read"),
    ({"x": {"rms": "sky.v_s", "divide_by": "abs(sky.c_sky)"}}, 1e-3, "summary.x.divide_by", "only numbers"),
    ({"x": {"rms": "sky.v_s", "divide_by": "sky.c_sky - 1000"}}, 1e-3, "summary.x.divide_by", "non-zero"),
    ({"x": {"rms": "sky.v_s", "divide_by": 0}}, 1e-3, "summary.x.divide_by", "non-zero"),
    ({"x": {"rms": "sky.v_s", "unit": 3}}, 1e-3, "summary.x.unit", "must be text"),
    ({"x": {"rms": "sky.v_s", "scale": 3}}, 1e-3, "summary.x.scale", "unknown key"),
])
def test_metric_option_messages(summary, interval, where, text):
    with pytest.raises(ScenarioError) as e:
        load_scenario(_skyhook(summary, interval=interval), backend="direct")
    assert len(e.value.problems) == 1, e.value.problems
    assert f": {where}: " in e.value.problems[0] and text in e.value.problems[0]


def test_shipped_vehicle_scenarios_validate():
    for path in (ISO, BUMP):
        sc = load_scenario(path)
        assert set(sc.components) == {"car", "actuator", "skyhook", "passive"}
        assert sc.inputs[("car", "z_r")].parameters == sc.inputs[("passive", "z_r")].parameters  # one road
        assert sc.inputs[("passive", "F_act")](0.0) == pytest.approx(default("m_l") * default("g"))


@pytest.fixture(scope="module")
def bump():
    return run_scenario(BUMP, backend="direct")


def test_bump_skyhook_against_passive(bump):
    m = bump.metrics
    static = (default("m_s") + default("m_u")) * default("g")
    assert m["tyre_load_rms_active"] == pytest.approx(math.sqrt(np.mean(bump["car.F_tyre_dyn"][:-1] ** 2)) / static)
    assert m["tyre_load_min_passive"] > -1.0 and m["tyre_load_min_active"] > -1.0  # the tyre never lifts off
    # the hump excites the body near its mode: skyhook takes a quarter or more off each peak and RMS
    for key in ("body_acc_peak", "body_acc_rms", "body_acc_wk_rms", "travel_peak", "travel_rms"):
        assert m[f"{key}_active"] < 0.8 * m[f"{key}_passive"], key
    # after the hump (t > 1.5 s) the skyhook car has settled, the passive one still bounces
    t = bump["time"]
    late = t > 1.5
    # (the levelling (S2)-(S3) adds a small slow rebound: 2.9 mm late against 1.3 mm without it; passive 27 mm)
    assert np.max(np.abs(bump["car.travel"][late])) < 0.15 * np.max(np.abs(bump["passive.travel"][late]))
    # the actuator follows the skyhook force (within its bandwidth), at a modest energy cost
    assert m["force_tracking_rms"] < 0.25 * np.std(bump["skyhook.F_ref"])  # 34 N against 216 N
    assert m["energy"] == pytest.approx(bump["actuator.E_elec"][-1])
    assert m["power_mean"] == pytest.approx(m["energy"] / 3.0, rel=1e-9)
    assert 0.0 < m["power_mean"] < m["power_peak"]


def test_iso8608_road_skyhook_against_passive():
    res = run_scenario(ISO, backend="direct", overrides={"simulation.stop_time": 6.0})
    m = res.metrics
    z = res["car.z_r"]
    assert 0.01 < np.std(z) < 0.03  # class C: about 15 mm RMS over the ISO band
    assert m["travel_rms_active"] < 0.9 * m["travel_rms_passive"]
    assert m["body_acc_rms_active"] < m["body_acc_rms_passive"]
    # Wk weighs the 4-8 Hz band the skyhook barely touches: the weighted RMS differs little
    assert m["body_acc_wk_rms_active"] == pytest.approx(m["body_acc_wk_rms_passive"], rel=0.1)
    assert m["power_mean"] > 0.0 and m["energy"] == pytest.approx(m["power_mean"] * 4.0, rel=1e-9)


# --- ride height (issue 8, item 5): the levelling through the master --------------------

NO_LEVELLING = {"skyhook.k_level": 0.0, "skyhook.ki_level": 0.0}  # the plain skyhook law of issue 5


def _road_step_without_passive_spring(overrides):
    doc = {"wiring": "quarter_car",
           "components": {"car": {"parameters": {"k_s": 0.0}}},
           "inputs": {"car.z_r": {"step": {"time": 0.5, "before": 0.0, "after": 0.01}}},
           "simulation": {"stop_time": 5.0, "step": 1e-3},
           "record": {"variables": ["car.travel", "skyhook.travel", "skyhook.F_ref"]}}
    return run_scenario(doc, backend="direct", overrides=overrides)


def test_a_car_without_passive_spring_levels_after_a_road_step():
    """A 10 mm kerb under a car whose body the VGA alone carries (k_s = 0), through the master:
    the wiring feeds car.travel to the skyhook, and the body is back within 1 mm of its ride
    height 3 s after the step (measured: from 1.6 s after it); with the plain skyhook law the
    suspension stays 6 mm compressed. The VGA's hold (on by default) is off here: it holds the arm
    while the force error is within F_hold, and on a body the VGA alone carries that band leaves a
    ride-height error (3.9 mm measured; docs/full-vehicle.md, "The VGA's hold")."""
    held = _road_step_without_passive_spring({})
    assert np.max(np.abs(held["car.travel"][held["time"] >= 3.5])) < 5e-3
    new = _road_step_without_passive_spring({"actuator.hold": False})
    t, x = new["time"], new["car.travel"]
    np.testing.assert_array_equal(new["skyhook.travel"], x)  # connected (Gauss-Seidel: no delay)
    assert x.min() < -0.01  # the step really compressed the suspension
    assert np.max(np.abs(x[t >= 3.5])) < 1e-3
    old = _road_step_without_passive_spring({**NO_LEVELLING, "actuator.hold": False})
    assert np.all(np.abs(old["car.travel"][old["time"] >= 3.5]) > 5e-3)


@pytest.mark.e2e  # three 12 s road runs: 10 s
def test_levelling_keeps_the_class_c_comfort():
    """Class C, 80 km/h, the shipped scenario (default car, k_s = 20 kN/m): with the levelling the
    Wk-weighted body acceleration is not worse than with the plain skyhook law (measured 1.114
    against 1.116 m/s2 at 1 ms); unfiltered (T_level = 0) the levelling stiffness would make it
    worse (1.129), which is why (S3) filters the travel."""
    lev = run_scenario(ISO, backend="direct").metrics
    old = run_scenario(ISO, backend="direct", overrides=NO_LEVELLING).metrics
    raw = run_scenario(ISO, backend="direct", overrides={"skyhook.T_level": 0.0}).metrics
    assert lev["body_acc_wk_rms_active"] <= old["body_acc_wk_rms_active"]
    assert lev["body_acc_rms_active"] <= 1.005 * old["body_acc_rms_active"]
    assert lev["travel_rms_active"] < 1.03 * old["travel_rms_active"]
    assert raw["body_acc_wk_rms_active"] > 1.005 * old["body_acc_wk_rms_active"]

