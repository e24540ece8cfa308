"""The comfort and energy map with the shipped controllers (sweeps/full_car_map.yaml): no active car
worse than the passive one in seat Wk, travel or dynamic tyre load at any point, and the EM car's
model-based law at its targets (docs/full-vehicle.md, "Model-based ride control")."""

from pathlib import Path

import pytest

from vga_fmu import sweep as S

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.e2e


@pytest.fixture(scope="module")
def map_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    S.run(S.load(ROOT / "sweeps" / "full_car_map.yaml"), out, workers=2, progress=False)
    return S.read_table(out / "sweep.csv")


def test_no_active_car_is_worse_than_passive_anywhere(map_rows):
    assert len(map_rows) == 9
    for r in map_rows:
        where = f"class {r['road.class']}, {r['road.speed_kmh']} km/h"
        for car in ("active", "em"):
            for m in ("seat_wk_rms", "travel_rms_FL", "travel_rms_RR", "tyre_load_rms_FL", "tyre_load_rms_RR"):
                assert float(r[f"{m}_{car}"]) <= float(r[f"{m}_passive"]), (where, car, m)


def test_em_car_meets_its_comfort_targets(map_rows):
    """The EM car's seat Wk at least 20 % (50 km/h) and 30 % (80 km/h) below the passive car's, class C."""
    by = {(r["road.class"], float(r["road.speed_kmh"])): r for r in map_rows}
    for speed, target in ((50.0, 0.80), (80.0, 0.70)):
        r = by[("C", speed)]
        assert float(r["seat_wk_rms_em"]) <= target * float(r["seat_wk_rms_passive"]), speed
