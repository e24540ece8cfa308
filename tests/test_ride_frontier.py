"""The comfort-power frontier (sweeps/full_car_frontier.yaml, run by the sweeps' point function on the
direct backend): docs/ride-control.md's frontier table is this run, and the EM car's law keeps travel
and tyre load below the passive car's at every weight."""

from pathlib import Path

import pytest
import yaml

from vga_fmu.sweep.points import ride_metrics

pytestmark = pytest.mark.e2e
ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "sweeps" / "full_car_frontier.yaml"
SCENARIO = str(ROOT / "scenarios" / "full_car_iso8608_C.yaml")
BOUNDED = ("travel_rms_FL", "travel_rms_RR", "tyre_load_rms_FL", "tyre_load_rms_RR")


@pytest.fixture(scope="module")
def frontier():
    spec = yaml.safe_load(SWEEP.read_text())
    out = {}
    for point in spec["points"]:
        values = {**spec.get("fixed", {}), **point}
        out[(point["road.class"], float(point["road.speed_kmh"]), float(point["em_ctl.rho_ride"]),
             float(point["ctl.rho_ride"]))] = ride_metrics(values, SCENARIO, backend="direct")
    return out


def _doc_rows():
    text = (ROOT / "docs" / "ride-control.md").read_text()
    section = text[text.index("## 5. The frontier"):text.index("## 6.")]
    return [[c.strip() for c in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith("| ") and "(LQR)" in line]


def test_the_docs_frontier_table_is_the_run(frontier):
    rows = _doc_rows()
    assert len(rows) == 2 * len(frontier)
    for cells in rows:
        cls, kmh = cells[0].split(",")
        car = "em" if cells[1].startswith("EM") else "active"
        rho = float(cells[2])
        key = next(k for k in frontier if k[0] == cls.strip() and k[1] == float(kmh.split()[0])
                   and (k[2] if car == "em" else k[3]) == rho)
        m = frontier[key]
        wk, ratio = cells[3].replace(")", "").split("(")
        assert float(wk) == pytest.approx(m[f"seat_wk_rms_{car}"], abs=5e-4), cells
        assert float(ratio) == pytest.approx(m[f"seat_wk_rms_{car}"] / m["seat_wk_rms_passive"], abs=5e-4), cells
        for cell, names in ((cells[4], BOUNDED[:2]), (cells[5], BOUNDED[2:])):
            for x, name in zip(cell.split("/"), names):
                assert float(x) == pytest.approx(m[f"{name}_{car}"] / m[f"{name}_passive"], abs=5e-4), (cells, name)
        power = m["em_bus_power_mean" if car == "em" else "vga_bus_power_mean"]
        assert float(cells[6]) == pytest.approx(power, abs=0.05), cells


def test_em_law_within_the_passive_cars_travel_and_tyre_load_at_every_weight(frontier):
    worse = [f"{k} {name}" for k, m in frontier.items() for name in BOUNDED
             if m[f"{name}_em"] > m[f"{name}_passive"]]
    assert not worse


@pytest.mark.parametrize("c_sky", [0.0, 2500.0, 8000.0])
def test_the_docs_tradeoff_rows_are_the_run(c_sky):
    """docs/full-vehicle.md, the c_sky trade-off: the class C rows at three gains are this run's
    (sweeps/full_car_tradeoff.yaml's point on the direct backend), rounded as printed."""
    from vga_fmu.cosim import run_scenario
    from vga_fmu.sweep.points import road_scenario

    spec = yaml.safe_load((ROOT / "sweeps" / "full_car_tradeoff.yaml").read_text())
    doc, overrides = road_scenario({**spec["fixed"], "road.class": "C", "*.c_sky": c_sky}, SCENARIO)
    m = run_scenario(doc, overrides=overrides, base_dir=ROOT / "scenarios", backend="direct").metrics
    text = (ROOT / "docs" / "full-vehicle.md").read_text()
    section = text[text.index("**Trade-off: comfort against power"):text.index("## 15.")]
    row = next(line for line in section.splitlines() if line.startswith(f"| C | {c_sky:g} |"))
    cells = [float(c) for c in row.strip("|").split("|")[1:]]
    assert cells[1] == pytest.approx(m["seat_wk_rms_passive"], abs=5e-4)
    assert cells[2] == pytest.approx(m["seat_wk_rms_active"], abs=5e-4)
    assert cells[3] == pytest.approx(m["vga_bus_power_mean"], abs=0.05)
    assert cells[4] == pytest.approx(m["roll_rate_rms_active"], abs=5e-5)
