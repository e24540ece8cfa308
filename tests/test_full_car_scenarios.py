"""The full-car scenarios (issue 10): valid as shipped, and a shortened cornering run through the
FMUs against the analytic results (the full runs are the CLI's: docs/full-vehicle.md)."""

from pathlib import Path

import pytest
import yaml

from vga_fmu import energy
from vga_fmu.cosim import load_scenario, run_scenario
from vga_fmu.parameters import Bus
from vga_fmu.vehicle.em_actuator import EmActuatorParameters
from vga_fmu.vehicle.full_car import FullCarParameters, steady_roll

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("full_car_cornering", "full_car_braking", "full_car_iso8608_C", "full_car_bump_left")


@pytest.mark.parametrize("name", NAMES)
def test_shipped_scenarios_validate(name):
    sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
    assert {"passive", "car", "em_car", "ctl", "em_ctl"} <= set(sc.components)
    assert {m.name for m in sc.metrics} >= {"vga_energy", "em_energy"}


def test_cornering_contract_keys():
    sc = load_scenario(ROOT / "scenarios" / "full_car_cornering.yaml")
    names = {m.name for m in sc.metrics}
    assert {"roll_steady_passive", "roll_steady_active", "vga_power_mean", "em_power_mean"} <= names
    m = {m.name: m for m in sc.metrics}
    assert (m["roll_steady_active"].t_from, m["roll_steady_active"].t_to) == (3.0, 7.0)
    assert m["vga_power_mean"].terms == tuple(f"vga_{c}.E_elec" for c in ("FL", "FR", "RL", "RR"))


@pytest.mark.parametrize("geometry", [pytest.param({}, id="saloon"),
                                      pytest.param({"h_rc_f": 0.0, "h_rc_r": 0.0, "h_pc": 0.0}, id="ground",
                                                   marks=pytest.mark.e2e)])  # 8 s each
def test_short_cornering_through_the_fmus(tmp_path, geometry):
    """0.5 g reached in 0.5 s, held 1.5 s: the passive car rolls as the analytic roll stiffness
    says, the VGA car on its tyres only; the EM car pays the copper loss of the roll moment that
    passes through the suspension (all of it with the centres at the ground), the VGAs a small
    fraction of it; the four-corner sums are the sums of the corners."""
    doc = yaml.safe_load((ROOT / "scenarios" / "full_car_cornering.yaml").read_text())
    ay = 0.5 * 9.81
    sig = {"ramp": {"start": 0.2, "stop": 0.7, "from": 0.0, "to": ay}}
    for k in ("passive.a_y", "car.a_y", "ctl.a_y", "em_car.a_y", "em_ctl.a_y"):
        doc["inputs"][k] = sig
    doc["simulation"]["stop_time"] = 2.2
    for spec in doc["summary"].values():
        if "from" in spec:
            spec["from"], spec["to"] = 1.2, 2.2
    res = run_scenario(doc, out_dir=tmp_path / "out", base_dir=ROOT / "scenarios",
                       overrides={f"*.{k}": v for k, v in geometry.items()})
    m = res.metrics
    P, E = FullCarParameters(**geometry), EmActuatorParameters()
    assert m["roll_steady_passive"] == pytest.approx(steady_roll(P, ay), rel=0.02)
    assert m["roll_steady_active"] < 0.25 * m["roll_steady_passive"]
    # EM: copper loss of the feed-forward moment m (h - h_rc) a_y (the part through the suspension),
    # half per axle, R (dF / K)^2 at each corner
    M = P.m_body * P.roll_arm * ay
    copper = sum(2 * E.R_em * (0.5 * M / t / E.K_em) ** 2 for t in (P.t_f, P.t_r))
    assert m["em_power_mean"] == pytest.approx(copper, rel=0.1)
    assert m["vga_power_mean"] < 0.1 * m["em_power_mean"]
    assert m["vga_power_mean"] == pytest.approx(sum(m[f"vga_power_{c}"] for c in ("FL", "FR", "RL", "RR")),
                                                rel=1e-9)
    assert res.summary["metric_definitions"]["vga_energy"]["of"].count(" + ") == 3
    assert (tmp_path / "out" / "cornering_energy.png").stat().st_size > 5000
    # bus power: the terminal power plus the drive losses, at least the four idle losses
    idle = 4 * Bus().P_idle
    for car in ("vga", "em"):
        assert m[f"{car}_bus_power_mean"] >= m[f"{car}_power_mean"] + idle  # equal: a held VGA, no current
        split = m[f"{car}_energy_split"]  # the audit (A1) over the run closes
        assert split["closure"] < 0.01 and abs(split["residual"]) < 0.01 * abs(split["bus"])
        assert split["bus"] == pytest.approx(m[f"{car}_bus_energy"], rel=1e-12)
    assert m["em_energy_split"]["copper"] > 0.9 * m["em_energy_split"]["bus"]  # holding costs copper
    # the motor-constant table (docs/full-vehicle.md, section 12): the hold's copper at K_m = 50 and 200
    for K_m in (50.0, 200.0):
        assert energy.copper_at(m["em_power_mean"], 100.0, K_m) == pytest.approx(copper * (100.0 / K_m) ** 2, rel=0.1)
    assert (tmp_path / "out" / "cornering_energy_split.png").stat().st_size > 5000


def test_short_class_C_energy_splits_close(tmp_path):
    """1.5 s of the class C road: both cars' bus energy accounted for to < 1 % by the audit (A1)."""
    doc = yaml.safe_load((ROOT / "scenarios" / "full_car_iso8608_C.yaml").read_text())
    doc["simulation"]["stop_time"] = 1.5
    for spec in doc["summary"].values():
        if "from" in spec:
            spec["from"] = 0.3
        if "to" in spec:
            spec["to"] = 1.5
    doc["plots"] = []
    res = run_scenario(doc, backend="direct", base_dir=ROOT / "scenarios")
    m = res.metrics
    for car in ("vga", "em"):
        split = m[f"{car}_energy_split"]
        assert split["closure"] < 0.01 and abs(split["residual"]) < 0.01 * abs(split["bus"])
        assert split["bus"] == pytest.approx(m[f"{car}_bus_power_mean"] * 1.2, rel=1e-9)
    v = m["vga_energy_split"]
    assert v["friction"] > 0 and v["copper"] > 0 and v["drive"] > 0  # the rough road's losses


def test_sum_metric_and_bars_panel_are_checked():
    from vga_fmu.cosim import ScenarioError

    doc = yaml.safe_load((ROOT / "scenarios" / "full_car_cornering.yaml").read_text())
    doc["summary"] = {"bad_sum": {"mean": {"sum": []}}, "unrecorded": {"mean": {"sum": ["car.roll", "car.z"]}}}
    doc["plots"] = [{"file": "x.png", "panels": [{"y": ["car.roll"], "bars": "sideways"}]}]
    with pytest.raises(ScenarioError) as e:
        load_scenario(doc, base_dir=ROOT / "scenarios")
    text = "\n".join(e.value.problems)
    assert "summary.bad_sum.mean: must be a recorded variable, [a, b] for the difference a - b, or {sum:" in text
    assert "summary.unrecorded.mean: car.z is not recorded" in text
    assert "plots[0].panels[0].bars: must be 'delta'" in text
