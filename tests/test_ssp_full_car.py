"""SSP export of the full car on the class C road: libcosim (OSP) and Ecos run the system, its
four VgaActuator instances, four EmActuator instances and four RoadProfile FMUs (the rear ones
delayed by wheelbase / speed), unmodified, like the master's osp-fixed-step (1e-9 relative; for
Ecos the state outputs at the same instant and the inputs one sample earlier, as for the quarter
car in tests/test_ssp.py)."""

from pathlib import Path

import numpy as np
import pytest
import yaml
from fmuhost import ecos_run, libcosim_run

from vga_fmu.cosim import load_scenario, run_scenario
from vga_fmu.ssp import PARAMETER_SET, check_ssp, export_ssp

ROOT = Path(__file__).resolve().parent.parent
ISO = ROOT / "scenarios" / "full_car_iso8608_C.yaml"
STOP = 0.3  # s: past the rear wheels' delay (0.13 s); short keeps the test fast
H = 1e-3
RECORD = {"car": ["roll", "a_seat", "travel_FL", "travel_RR", "F_tyre_dyn_RL"], "passive": ["roll", "a_seat"],
          "em_car": ["pitch_rate", "travel_RL"], "vga_FL": ["F_act", "E_elec", "gamma"], "vga_RR": ["F_act"],
          "em_FR": ["F_act", "E_elec"], "ctl": ["F_ref_RL"]}
INPUTS = {"vga_FL": ["F_ref", "alpha"], "car": ["F_act_FL", "z_r_RL"], "em_FR": ["F_ref"]}


@pytest.fixture(scope="module")
def export(fmu_paths, tmp_path_factory):
    fmu_dir = Path(next(iter(fmu_paths.values()))).parent
    out = tmp_path_factory.mktemp("ssp") / "full_car.ssp"
    return export_ssp(ISO, out, overrides={"simulation.stop_time": STOP}, fmu_dir=fmu_dir), fmu_dir


def _master(fmu_dir, variables):
    doc = yaml.safe_load(ISO.read_text())
    doc.pop("summary")
    doc.pop("plots")
    doc.pop("expect")  # bounds on the summary's metrics
    doc["simulation"].update(stop_time=STOP, algorithm="osp-fixed-step")
    doc["record"]["variables"] = list(variables)
    res = run_scenario(doc, base_dir=ISO.parent, fmu_dir=fmu_dir)
    return {k: np.asarray(res[k][1:]) for k in variables}


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / (1.0 + np.max(np.abs(b))))


def test_the_full_car_export_passes_the_structural_check(export):
    res, _ = export
    assert check_ssp(res.path) == []
    assert len(res.components) == 17


@pytest.mark.e2e  # libcosim on the full car: 3 s (the quarter car's in tests/test_ssp.py stays)
def test_libcosim_runs_the_full_car_like_the_master(export):
    pytest.importorskip("libcosimpy", reason="libcosimpy (OSP libcosim) is in the test extra for Python >= 3.11")
    res, fmu_dir = export
    got, n_slaves = libcosim_run(res.path, RECORD, STOP, H)
    assert n_slaves == 13 + 4  # the three cars' 13 components and four roads
    got.pop("time")
    ref = _master(fmu_dir, got)
    for k, v in got.items():
        assert _rel(v, ref[k]) < 1e-9, k
    assert np.ptp(got["vga_FL.gamma"]) > 1e-3 and np.ptp(got["car.roll"]) > 1e-5  # it really drove


def test_ecos_runs_the_full_car_like_the_master(export):
    res, fmu_dir = export
    rec = {c: RECORD.get(c, []) + INPUTS.get(c, []) for c in {**RECORD, **INPUTS}}
    got = ecos_run(res.path, rec, STOP, H, parameter_set=PARAMETER_SET)
    got.pop("time")
    ref = _master(fmu_dir, got)
    sc = load_scenario(ISO, overrides={"simulation.stop_time": STOP}, outputs=False)
    checked = 0
    for k, v in got.items():
        c, name = k.split(".")
        var = sc.components[c].interface.variables[name]
        if var.causality == "input":  # Ecos: the input set at t for the next step; master: the one that ended at t
            assert _rel(v[:-1], ref[k][1:]) < 1e-9, k
        elif not sc.components[c].interface.feedthrough(name):
            assert _rel(v, ref[k]) < 1e-9, k
        else:
            continue  # sampled after the next inputs are set (tests/test_ssp.py)
        checked += 1
    assert checked >= 14
    assert np.ptp(got["vga_FL.gamma"]) > 1e-3 and np.ptp(got["car.roll"]) > 1e-5
