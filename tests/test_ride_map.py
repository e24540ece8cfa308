"""The comfort map with the shipped controllers (the points of sweeps/full_car_map.yaml, run by the
sweeps' point function on the direct backend): no active car worse than the passive one in seat Wk,
front and rear travel or dynamic tyre load, and the co-simulated EM car as the design's linear model
of the master's loop (D5) predicts it (docs/ride-control.md)."""

from pathlib import Path

import pytest
import yaml

from vga_fmu.sweep.points import ride_metrics
from vga_fmu.vehicle import ride_design as rd
from vga_fmu.vehicle import ride_lqr
from vga_fmu.vehicle.full_car import FullCarParameters

pytestmark = pytest.mark.e2e
ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "sweeps" / "full_car_map.yaml"
SCENARIO = str(ROOT / "scenarios" / "full_car_iso8608_C.yaml")
METRICS = ("seat_wk_rms", "travel_rms_FL", "travel_rms_RR", "tyre_load_rms_FL", "tyre_load_rms_RR")


@pytest.fixture(scope="module")
def ride_map():
    grid = yaml.safe_load(SWEEP.read_text())["grid"]
    return {(c, float(v)): ride_metrics({"road.class": c, "road.speed_kmh": v}, SCENARIO, backend="direct")
            for c in grid["road.class"] for v in grid["road.speed_kmh"]}


def test_active_cars_never_worse_than_passive_on_the_map(ride_map):
    worse = [f"{c} {v:g} km/h {car} {m}: {p[f'{m}_{car}'] / p[f'{m}_passive']:.4f}"
             for (c, v), p in ride_map.items() for car in ("active", "em") for m in METRICS
             if p[f"{m}_{car}"] > p[f"{m}_passive"]]
    assert not worse, "worse than passive: " + "; ".join(worse)


def test_em_car_on_the_map_as_designed(ride_map):
    """At class C, 50 and 80 km/h the co-simulated seat Wk ratio of the EM car is within 3 % of what the
    linear model of the master's loop predicts for the design the controller computes."""
    p = FullCarParameters()
    for v in (50.0, 80.0):
        w_s, w_t, r_s = rd.design_weights(200.0, 0.01, v)
        K, _ = ride_lqr.lqr(p, 200.0, 0.01, w_s, w_t, v / 3.6, r_s_rear=r_s)
        predicted = rd.predict(p, K, 200.0, (v,))[v]["seat_wk"]
        m = ride_map[("C", v)]
        assert m["seat_wk_rms_em"] / m["seat_wk_rms_passive"] == pytest.approx(predicted, rel=0.03)


def test_em_car_meets_its_targets_at_class_c(ride_map):
    """The EM car's seat Wk at least 20 % below the passive car's at class C, 50 km/h and 30 % at 80 km/h,
    with every corner's travel and tyre-load RMS below the passive car's (the map's front left and
    rear right, the corners that bind)."""
    for v, bound in ((50.0, 0.80), (80.0, 0.70)):
        m = ride_map[("C", v)]
        assert m["seat_wk_rms_em"] / m["seat_wk_rms_passive"] <= bound, v
        assert all(m[f"{k}_em"] < m[f"{k}_passive"] for k in METRICS[1:]), v


def test_the_docs_map_table_is_the_run(ride_map):
    """docs/ride-control.md, section 4: every number of the map's table is this run's (rounded as printed)."""
    text = (ROOT / "docs" / "ride-control.md").read_text()
    section = text[text.index("## 4. The map with the shipped controllers"):text.index("## 5.")]
    rows = [line for line in section.splitlines() if line.startswith("| ") and line[2] in "ABC"]
    assert len(rows) == len(ride_map)
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        m = ride_map[(cells[0], float(cells[1]))]
        assert float(cells[2]) == pytest.approx(m["seat_wk_rms_passive"], abs=5e-4)
        for cell, name in zip(cells[3:8], METRICS):
            vga, em = (float(x) for x in cell.split("/"))
            assert vga == pytest.approx(m[f"{name}_active"] / m[f"{name}_passive"], abs=5e-4), (line, name)
            assert em == pytest.approx(m[f"{name}_em"] / m[f"{name}_passive"], abs=5e-4), (line, name)
        vga, em = (float(x) for x in cells[8].split("/"))
        assert vga == pytest.approx(m["vga_bus_power_mean"], abs=0.05)
        assert em == pytest.approx(m["em_bus_power_mean"], abs=0.05)
