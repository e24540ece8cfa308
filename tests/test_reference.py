"""Cross-check reference results: ``vga-fmu reference``, ``check_reference`` and ``vga-fmu compare``."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vga_fmu.reference import (ABS_TOL, REL_TOL, ReferenceError, check_reference, compare_files, csv_text,
                               read_csv, read_opt, write_reference)


def _vga_fmu(*args, cwd):
    return subprocess.run([sys.executable, "-m", "vga_fmu.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def refs(fmu_paths, tmp_path_factory):
    """Reference files of VgaActuator (the Fig. 11 case) and RoadProfile (no inputs), by the CLI."""
    out = tmp_path_factory.mktemp("refs")
    p = _vga_fmu("reference", fmu_paths["VgaActuator"], fmu_paths["RoadProfile"], "-o", out, cwd=out)
    assert p.returncode == 0, p.stdout + p.stderr
    return out


def test_reference_files_have_the_cross_check_layout(refs, fmu_paths):
    names = sorted(f.name for f in refs.iterdir() if f.name != ".vga-fmu-reference.json")  # + its marker
    assert names == ["RoadProfile_README.md", "RoadProfile_ref.csv", "RoadProfile_ref.opt", "RoadProfile_ref.png",
                     "VgaActuator_README.md", "VgaActuator_in.csv", "VgaActuator_ref.csv",
                     "VgaActuator_ref.opt", "VgaActuator_ref.png"]
    assert (refs / "VgaActuator_ref.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    opts = read_opt(refs / "VgaActuator_ref.opt")
    assert opts == {"StartTime": 0.0, "StopTime": 0.2, "StepSize": 1e-3, "RelTol": REL_TOL, "AbsTol": ABS_TOL}
    head = (refs / "VgaActuator_ref.csv").read_text().splitlines()[0]
    from fmpy import read_model_description

    md = read_model_description(str(fmu_paths["VgaActuator"]))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert head == ",".join(f'"{n}"' for n in ["time"] + outputs)  # quoted names, time first, every output
    assert outputs[:3] == ["F_act", "P_elec", "E_elec"]
    inputs = read_csv(refs / "VgaActuator_in.csv")
    assert inputs.dtype.names == ("time", "F_ref", "alpha")
    t = inputs["time"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.2) and len(t) == 201
    np.testing.assert_allclose(inputs["F_ref"], 3433.5 + 200.0 * np.sin(2 * np.pi * 10.0 * t), rtol=0, atol=1e-9)
    ref = read_csv(refs / "VgaActuator_ref.csv")
    assert ref["time"][-1] == pytest.approx(0.2) and len(ref) == 201
    # Fig. 11: static hold at the start, then tracking of the 200 N sine within about 10 N
    assert ref["F_act"][0] == 3433.5
    assert np.max(np.abs(ref["F_act"][100:] - inputs["F_ref"][100:])) < 60.0
    assert "Fig. 11" in (refs / "VgaActuator_README.md").read_text()
    assert "no _in.csv" in (refs / "RoadProfile_README.md").read_text()


def test_check_reference_round_trip(refs, fmu_paths):
    for model in ("VgaActuator", "RoadProfile"):
        results = check_reference(fmu_paths[model], refs)
        outputs = read_csv(refs / f"{model}_ref.csv").dtype.names[1:]
        assert [r.name for r in results] == [f"reference.{n}" for n in outputs]
        assert all(r.status == "pass" for r in results), results
        assert all(r.value.startswith("max |dev| ") for r in results)


def test_check_reference_catches_an_input_applied_one_step_late(refs, fmu_paths, tmp_path):
    """The RelTol of the .opt is tight enough to see a host that applies the inputs a step late."""
    for f in refs.glob("VgaActuator_*"):
        shutil.copy(f, tmp_path / f.name)
    inputs = read_csv(tmp_path / "VgaActuator_in.csv")
    late = inputs.copy()
    late["F_ref"][1:] = inputs["F_ref"][:-1]
    (tmp_path / "VgaActuator_in.csv").write_text(csv_text(late))
    bad = {r.name: r for r in check_reference(fmu_paths["VgaActuator"], tmp_path) if r.status == "fail"}
    assert "reference.F_act" in bad and "F_act deviates from the reference by" in bad["reference.F_act"].message


def test_check_reference_errors_name_what_is_missing(fmu_paths, tmp_path):
    (r,) = check_reference(fmu_paths["VgaActuator"], tmp_path)
    assert r.status == "error" and "no VgaActuator_ref.csv" in r.message
    (tmp_path / "x.fmu").write_text("not a zip")
    (r,) = check_reference(tmp_path / "x.fmu", tmp_path)
    assert r.status == "error" and "not an FMU" in r.message


def test_compare_passes_the_reference_and_fails_a_perturbed_variable(refs, tmp_path):
    ref = refs / "VgaActuator_ref.csv"
    p = _vga_fmu("compare", ref, ref, cwd=tmp_path)
    n_out = len(read_csv(ref).dtype.names) - 1  # one comparison per output column
    assert p.returncode == 0 and f"{n_out} passed, 0 failed" in p.stdout, p.stdout + p.stderr
    data = read_csv(ref)
    data["P_elec"][150] += 1.0  # 1 W against a bound of 1e-4 x 2837 W = 0.28 W
    mine = tmp_path / "mine.csv"
    mine.write_text(csv_text(data))
    junit = tmp_path / "compare.xml"
    p = _vga_fmu("compare", mine, ref, "--junit", junit, cwd=tmp_path)
    assert p.returncode == 1, p.stdout + p.stderr
    (fail,) = [line for line in p.stdout.splitlines() if line.strip().startswith("FAIL")]
    assert "reference.P_elec" in fail and "P_elec deviates from the reference by 1 at t = 0.15 s" in fail
    assert f"{n_out - 1} passed, 1 failed" in p.stdout
    assert 'failures="1"' in junit.read_text()
    # a looser tolerance from the command line lets it pass
    assert _vga_fmu("compare", mine, ref, "--rel-tol", "1e-3", cwd=tmp_path).returncode == 0


def test_compare_another_time_grid_is_interpolated(refs, tmp_path):
    ref = read_csv(refs / "VgaActuator_ref.csv")
    t = np.linspace(0.0, 0.2, 801)  # a 0.25 ms grid; a host prefixing the instance name
    names = [("time", float)] + [(f"vga.{n}", float) for n in ref.dtype.names[1:]]
    fine = np.zeros(t.size, dtype=names)
    fine["time"] = t
    for n in ref.dtype.names[1:]:
        fine[f"vga.{n}"] = np.interp(t, ref["time"], ref[n])
    (tmp_path / "fine.csv").write_text(csv_text(fine))
    results = compare_files(tmp_path / "fine.csv", refs / "VgaActuator_ref.csv")
    assert len(results) == len(ref.dtype.names) - 1 and all(r.status == "pass" for r in results), results


def test_compare_refuses_a_result_that_does_not_cover_the_run(refs, tmp_path):
    ref = read_csv(refs / "VgaActuator_ref.csv")
    (tmp_path / "short.csv").write_text(csv_text(ref[:101]))  # stops at 0.1 s
    p = _vga_fmu("compare", tmp_path / "short.csv", refs / "VgaActuator_ref.csv", cwd=tmp_path)
    assert p.returncode == 1
    assert "covers 0 .. 0.1 s (101 rows), not the reference's StartTime 0 s to StopTime 0.2 s" in p.stdout
    missing = ref[["time", "F_act"]]
    (tmp_path / "few.csv").write_text(csv_text(missing))
    results = compare_files(tmp_path / "few.csv", refs / "VgaActuator_ref.csv")
    assert {r.name: r.status for r in results}["reference.P_elec"] == "error"
    assert "has no column 'P_elec'" in [r for r in results if r.name == "reference.P_elec"][0].message


def test_compare_refuses_unreadable_files_with_exit_2(refs, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text('"time","F_act"\n0.0,1\n0.2,2\n0.1,3\n')
    p = _vga_fmu("compare", bad, refs / "VgaActuator_ref.csv", cwd=tmp_path)
    assert p.returncode == 2 and "must be the time, finite and non-decreasing" in p.stderr
    bad.write_text('"time","F_act"\n0.0,x\n')
    with pytest.raises(ReferenceError, match="line 2: not a number"):
        read_csv(bad)
    lone = tmp_path / "Lone_ref.csv"
    shutil.copy(refs / "VgaActuator_ref.csv", lone)
    with pytest.raises(ReferenceError, match="no options file beside the reference"):
        compare_files(lone, lone)
    (tmp_path / "Lone_ref.opt").write_text("StartTime, 0.0\nStopTime, 0.2\n")
    with pytest.raises(ReferenceError, match="StepSize is missing"):
        compare_files(lone, lone)
