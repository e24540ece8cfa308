"""docs/full-vehicle.md's generated tables (vga_fmu.analysis.fullcar_tables): the rewrite touches only
the marked blocks, the VGA's dynamic split by hand, and (e2e) every table equals a fresh run."""

import subprocess
import sys

import numpy as np
import pytest

from vga_fmu.analysis import fullcar_tables as ft
from vga_fmu.analysis.fullcar_runs import runs


def test_rewrite_replaces_only_the_marked_blocks():
    text = ("intro 1.0\n<!-- generated: bus -->\nold 2.0\n<!-- /generated: bus -->\nmiddle 3.0\n"
            "<!-- generated: other -->\nkept\n<!-- /generated: other -->\n")
    new, found = ft.rewrite(text, {"bus": "new 4.0\n"})
    assert found == ["bus"]
    assert new == ("intro 1.0\n<!-- generated: bus -->\nnew 4.0\n<!-- /generated: bus -->\nmiddle 3.0\n"
                   "<!-- generated: other -->\nkept\n<!-- /generated: other -->\n")
    assert ft.rewrite(new, {"bus": "new 4.0\n"})[0] == new  # idempotent


def test_every_block_of_the_page_has_a_generator():
    names = [m.group("name") for m in ft.MARK.finditer(ft.DOC.read_text())]
    assert sorted(set(names) - set(ft.OPTIONAL)) == sorted(ft.TABLES) and len(names) == len(set(names))


def test_dynamic_split_takes_the_static_load_times_the_net_travel_out_of_both_terms():
    """F_nom = 350 kg x 9.81 m/s2 = 3433.5 N; net travels -2, -1, 0, +1 mm: the static share is
    3433.5 x (-0.002) J = -6.867 J, taken out of W_mech and given to the spring term."""
    names = ["time"] + [f"car.travel_{c}" for c in ft.CORNERS]
    data = np.rec.fromarrays([np.array([0.0, 1.0, 2.0]), np.array([0.0, 0.5, -2e-3]), np.array([1e-3, 0.0, 0.0]),
                              np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 1e-3])], names=names)
    sp = {"bus": 10.0, "mechanical": -5.0, "spring": 6.0, "copper": 9.0, "residual": 0.0}
    out = ft.dynamic_split(sp, data, np.array([True, True, True]))
    assert out["static"] == pytest.approx(-6.867, rel=1e-12)
    assert out["mechanical"] == pytest.approx(-5.0 + 6.867, rel=1e-12)
    assert out["spring"] == pytest.approx(6.0 - 6.867, rel=1e-12)
    assert out["mechanical"] + out["spring"] == pytest.approx(sp["mechanical"] + sp["spring"], rel=1e-12)
    assert out["bus"] == sp["bus"] and out["residual"] == sp["residual"]


def test_the_runs_flip_the_hold_against_its_default():
    from vga_fmu.analysis.fullcar_runs import hold_default

    r = runs()
    assert r["class_C"][1] == {} and set(r["class_C_flip"][1].values()) == {not hold_default()}


@pytest.mark.e2e
def test_the_page_equals_fresh_runs(tmp_path):
    """Every generated table of docs/full-vehicle.md equals what the runs give now (about 15 runs)."""
    p = subprocess.run([sys.executable, "-m", "vga_fmu.analysis.fullcar_tables", "--check", "--results",
                        str(tmp_path / "runs")], capture_output=True, text=True, timeout=3600)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-2000:]
