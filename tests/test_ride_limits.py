"""What holds the EM car back on class C at 120 km/h (docs/ride-control.md, section 4;
vga_fmu.analysis.ride_limits): the table in the docs is the run, and the run says what the docs say."""

from pathlib import Path

import pytest

from vga_fmu.analysis import ride_limits as rl
from vga_fmu.vehicle.full_car import CORNERS

pytestmark = pytest.mark.e2e
DOC = Path(__file__).resolve().parents[1] / "docs" / "ride-control.md"


@pytest.fixture(scope="module")
def results():
    return rl.run_cases()


def _case(results, label, cls, v):
    return next(r for (lb, c, speed, _), r in results if (lb, c, speed) == (label, cls, v))


def test_the_docs_table_is_the_run(results):
    text = DOC.read_text()
    start, end = "<!-- generated: ride_limits -->\n", "\n<!-- /generated: ride_limits -->"
    block = text[text.index(start) + len(start):text.index(end)]
    assert block == rl.table(results)


def test_bounds_and_bus_hold_the_law_back_on_a_rough_road_at_speed(results):
    c120, free, a120 = (_case(results, *k) for k in (("shipped", "C", 120.0), ("unlimited", "C", 120.0),
                                                      ("shipped", "A", 120.0)))
    assert all(c120[c]["bound"] > 0.4 and c120[c]["voltage"] > 0.15 for c in CORNERS)
    assert all(free[c]["voltage"] == 0.0 for c in CORNERS)  # nothing at a 2 kV limit
    assert free["seat_wk_ratio"] < c120["seat_wk_ratio"] - 0.05
    # on class A the same law stays inside both limits and rides as designed (-14.7 %)
    assert all(a120[c]["bound"] < 0.05 and a120[c]["voltage"] < 0.01 for c in CORNERS)
    assert a120["seat_wk_ratio"] == pytest.approx(0.853, abs=0.01)
