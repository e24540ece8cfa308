"""What cannot be a reference is refused: ``vga-fmu compare``, ``check --reference``, ``reference -o``.

A third fault campaign on the cross-check tools, as a CI job meets them with a supplier's files:
a ``_ref.csv`` holding ``inf``; ``_ref.opt`` tolerances of ``1e300``, ``inf``, 0 or below;
steps of 0, below 0, or so small (or a stop time so late) that the run would never end; a reference
of only the time column (compares nothing); ``reference -o`` over a folder of the user's own files.
Each is ``clear`` (exit 2, or an error result, naming the file and what is wrong) where before it
passed a wrong result (``silent``), ran for ever (``hang``) or replaced the user's files (``lost``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vga_fmu.cli import main
from vga_fmu.reference import check_reference, write_reference

MAX_REL_TOL, MAX_ABS_TOL, MAX_STEPS = 0.1, 1.0, 1_000_000  # the bounds the docs state

OPT = {"StartTime": "0.0", "StopTime": "1.0", "StepSize": "0.1", "RelTol": "0.0001"}


def _files(folder: Path, ref_rows=None, opt=None, header='"time","y"') -> tuple[Path, Path]:
    """M_ref.csv (y = t, or ``ref_rows``), M_ref.opt (``OPT`` updated by ``opt``) and a result
    that is wrong by 50 % (y = 1.5 t): every case below must not pass it."""
    rows = ref_rows if ref_rows is not None else [(i * 0.1, i * 0.1) for i in range(11)]
    ref = folder / "M_ref.csv"
    ref.write_text(header + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows))
    opts = dict(OPT, **(opt or {}))
    (folder / "M_ref.opt").write_text("".join(f"{k}, {v}\n" for k, v in opts.items()))
    res = folder / "res.csv"
    res.write_text('"time","y"\n' + "".join(f"{i * 0.1!r},{1.5 * i * 0.1!r}\n" for i in range(11)))
    return ref, res


def test_a_wrong_result_fails_against_a_sound_reference(tmp_path, capsys):
    ref, res = _files(tmp_path)
    assert main(["compare", str(res), str(ref)]) == 1
    assert "FAIL" in capsys.readouterr().out


@pytest.mark.parametrize("value", ["inf", "-inf", "nan"])
def test_a_reference_holding_non_finite_values_is_refused(value, tmp_path, capsys):
    rows = [(i * 0.1, i * 0.1) for i in range(11)]
    rows[5] = (0.5, float(value))
    ref, res = _files(tmp_path, rows)
    assert main(["compare", str(res), str(ref)]) == 2
    err = capsys.readouterr().err
    assert f"{ref}: y is {float(value)!r} at line 7 (t = 0.5 s): a reference holds finite numbers only" in err


@pytest.mark.parametrize("key,value,says", [
    ("RelTol", "1e300", f"RelTol 1e+300 must be a finite number > 0 and at most {MAX_REL_TOL:g}"),
    ("RelTol", "0.5", "RelTol 0.5 must be"),
    ("RelTol", "0", "RelTol 0.0 must be"),
    ("RelTol", "-1e-4", "RelTol -0.0001 must be"),
    ("RelTol", "inf", "RelTol is missing or not a number"),
    ("AbsTol", "inf", f"AbsTol inf must be a finite number >= 0 and at most {MAX_ABS_TOL:g}"),
    ("AbsTol", "1e300", "AbsTol 1e+300 must be"),
    ("AbsTol", "-1", "AbsTol -1.0 must be"),
    ("StepSize", "-0.1", "StepSize -0.1 must be a positive communication step"),
    ("StepSize", "0", "StepSize 0 must be a positive communication step"),
    ("StepSize", "1e-300", f"more than the {MAX_STEPS:,} a reference run may take"),
    ("StopTime", "1e9", f"more than the {MAX_STEPS:,} a reference run may take"),
])
def test_options_that_cannot_make_a_reference_are_refused(key, value, says, tmp_path, capsys):
    ref, res = _files(tmp_path, opt={key: value})
    assert main(["compare", str(res), str(ref)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'M_ref.opt'}: " in err and says in err, err


@pytest.mark.parametrize("flag,value", [("--rel-tol", "1e300"), ("--rel-tol", "nan"), ("--abs-tol", "inf")])
def test_tolerances_given_on_the_command_line_are_held_to_the_same_bounds(flag, value, tmp_path, capsys):
    ref, res = _files(tmp_path)
    assert main(["compare", str(res), str(ref), flag, value]) == 2
    assert "--rel-tol/--abs-tol: " in capsys.readouterr().err


def test_a_reference_of_only_the_time_column_compares_nothing_and_fails(tmp_path, capsys):
    ref, res = _files(tmp_path, [(i * 0.1,) for i in range(11)], header='"time"')
    assert main(["compare", str(res), str(ref)]) == 2
    assert f"{ref}: holds no variable besides time: it compares nothing" in capsys.readouterr().err


# --- with an FMU: check --reference and reference -o ---------------------------------------------

@pytest.fixture(scope="module")
def road_refs(fmu_paths, tmp_path_factory):
    out = tmp_path_factory.mktemp("road_refs")
    write_reference(fmu_paths["RoadProfile"], out)
    return out


@pytest.mark.parametrize("step,says", [("0.0", "StepSize 0 must be a positive"),
                                       ("-0.001", "StepSize -0.001 must be a positive"),
                                       ("1e-300", "a reference run may take")])
def test_check_reference_refuses_a_step_it_cannot_run(step, says, road_refs, fmu_paths, tmp_path):
    import shutil

    refs = tmp_path / "refs"
    shutil.copytree(road_refs, refs)
    opt = refs / "RoadProfile_ref.opt"
    opt.write_text("".join(f"StepSize, {step}\n" if ln.startswith("StepSize") else ln + "\n"
                           for ln in opt.read_text().splitlines()))
    results = check_reference(fmu_paths["RoadProfile"], refs)
    assert [(r.name, r.status) for r in results] == [("reference", "error")]
    assert says in results[0].message and str(opt) in results[0].message


def test_check_reference_refuses_an_inf_in_the_reference(road_refs, fmu_paths, tmp_path):
    import shutil

    refs = tmp_path / "refs"
    shutil.copytree(road_refs, refs)
    ref = refs / "RoadProfile_ref.csv"
    lines = ref.read_text().splitlines()
    cells = lines[3].split(",")
    cells[1] = "inf"
    lines[3] = ",".join(cells)
    ref.write_text("\n".join(lines) + "\n")
    results = check_reference(fmu_paths["RoadProfile"], refs)
    assert [(r.name, r.status) for r in results] == [("reference", "error")]
    assert "a reference holds finite numbers only" in results[0].message


def test_reference_out_refuses_a_folder_of_the_users_files(fmu_paths, tmp_path, capsys):
    out = tmp_path / "refs"
    out.mkdir()
    mine = {"RoadProfile_ref.csv": "my own reference\n", "README.md": "my notes\n"}
    for name, text in mine.items():
        (out / name).write_text(text)
    assert main(["reference", str(fmu_paths["RoadProfile"]), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"output folder {out} holds files vga-fmu reference did not write (README.md, RoadProfile_ref.csv)" \
        in err
    assert {p.name: p.read_text() for p in out.iterdir()} == mine


def test_reference_out_writes_into_an_empty_folder_and_again_into_its_own(fmu_paths, tmp_path, capsys):
    out = tmp_path / "refs"
    out.mkdir()
    assert main(["reference", str(fmu_paths["RoadProfile"]), "-o", str(out)]) == 0
    first = sorted(p.name for p in out.iterdir())
    assert ".vga-fmu-reference.json" in first and "RoadProfile_ref.csv" in first
    assert main(["reference", str(fmu_paths["RoadProfile"]), "-o", str(out)]) == 0  # its own folder
    assert sorted(p.name for p in out.iterdir()) == first
    (out / "notes.txt").write_text("mine")
    assert main(["reference", str(fmu_paths["RoadProfile"]), "-o", str(out)]) == 2
    assert "(notes.txt)" in capsys.readouterr().err


def test_a_reference_run_that_fails_leaves_no_temporary_folder(fmu_paths, tmp_path, monkeypatch):
    """fmpy's simulate_fmu removes its extraction only after a run that returned; the reference
    tools extract themselves and remove it on every exit."""
    import tempfile

    import fmpy

    real_extract = fmpy.extract

    def failing(filename, *a, **k):  # as fmpy does: extract (when given an archive), then fail
        if not Path(filename, "modelDescription.xml").is_file():
            real_extract(filename)
        raise RuntimeError("fmi2DoStep failed")

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.setattr(fmpy, "simulate_fmu", failing)
    with pytest.raises(RuntimeError, match="fmi2DoStep failed"):
        write_reference(fmu_paths["RoadProfile"], tmp_path / "out")
    assert list(tmp.iterdir()) == []


def test_compare_arrays_with_nothing_to_compare_is_an_error():
    from vga_fmu.reference import compare_arrays

    t = np.linspace(0, 1, 11)
    ref = np.array(list(zip(t)), dtype=[("time", float)])
    res = np.array(list(zip(t, t)), dtype=[("time", float), ("y", float)])
    out = compare_arrays(res, ref, {"StartTime": 0.0, "StopTime": 1.0, "RelTol": 1e-4})
    assert [(r.name, r.status) for r in out] == [("reference", "error")]
