"""Command-line conventions: ``python -m vga_fmu``, many paths for ``validate``, a help line for every
option, ``-q``, ``-o DIR`` meaning DIR, run output a person reads."""

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from vga_fmu.cli import main, make_parser
from vga_fmu.cosim.clitools import log_once as _log_once, rtf_text

ROOT = Path(__file__).resolve().parent.parent
SCEN = ROOT / "scenarios"


@pytest.mark.unit
def test_python_dash_m_is_the_console_script(tmp_path):
    from vga_fmu import __version__

    p = subprocess.run([sys.executable, "-m", "vga_fmu", "--version"], capture_output=True, text=True,
                       cwd=tmp_path, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == f"vga-fmu {__version__}", p.stderr
    h = subprocess.run([sys.executable, "-m", "vga_fmu", "validate", "-h"], capture_output=True, text=True,
                       cwd=tmp_path, timeout=60)
    assert h.returncode == 0 and h.stdout.startswith("usage: python -m vga_fmu validate")


#: the documented ``python -m`` entries (README.md, docs/, CONTRIBUTING.md, .ci/run): each an
#: ``if __name__ == "__main__":`` block (or a __main__.py) calling its module of vga_fmu.cli
ENTRIES = ("vga_fmu", "vga_fmu.cli", "vga_fmu.contract", "vga_fmu.docgen", "vga_fmu.fmi.catalogue",
           "vga_fmu.fmi.cython_build", "vga_fmu.vehicle.ride_design", "vga_fmu.analysis.fullcar_tables",
           "vga_fmu.analysis.fullcar_runs", "vga_fmu.contract.cli")


@pytest.mark.unit
def test_every_python_dash_m_entry_reaches_its_command_line(tmp_path):
    """Each entry, in a fresh process in another folder, prints its argparse help and exits 0."""
    procs = {m: subprocess.Popen([sys.executable, "-m", m, "--help"], cwd=tmp_path, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True) for m in ENTRIES}
    for m, p in procs.items():
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0 and out.startswith("usage: ") and "--help" in out, (m, err[-2000:])
    assert list(tmp_path.iterdir()) == []  # --help writes nothing


def _subparsers(ap):
    for a in ap._actions:
        if isinstance(a, argparse._SubParsersAction):
            yield from a.choices.items()


@pytest.mark.unit
def test_every_option_has_a_help_line():
    missing = []
    for name, sp in _subparsers(make_parser()):
        for a in sp._actions:
            if not a.help or a.help == argparse.SUPPRESS:
                missing.append(f"{name} {'/'.join(a.option_strings) or a.dest}")
    assert not missing, missing


@pytest.mark.unit
@pytest.mark.parametrize("cmd", ["run", "test", "build", "validate"])
def test_long_commands_take_quiet(cmd):
    sp = dict(_subparsers(make_parser()))[cmd]
    assert any("-q" in a.option_strings for a in sp._actions)


@pytest.mark.unit
def test_validate_takes_files_and_folders(tmp_path, capsys):
    assert main(["validate", str(SCEN / "force_step.yaml"), str(SCEN / "fig11_force_tracking.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.count(": OK: scenario") == 2
    assert main(["validate", "-q", str(SCEN)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(list(SCEN.glob("*.yaml"))) and all(": OK: scenario" in ln for ln in lines)
    assert main(["validate", str(SCEN / "force_step.yaml"), str(tmp_path / "nosuch.yaml")]) == 2
    cap = capsys.readouterr()
    assert "nosuch.yaml: no such file or folder" in cap.err and ": OK: scenario" in cap.out
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCEN / "fig11_force_tracking.yaml").read_text().replace("step: 1.0e-4", "step: 3.0e-4"))
    assert main(["validate", str(bad), str(SCEN / "force_step.yaml")]) == 2
    assert "does not divide the stop time" in capsys.readouterr().err


@pytest.mark.unit
def test_real_time_factor_says_its_direction():
    assert rtf_text(2.4) == "real-time factor 2.4 (simulated s per wall s)"
    assert rtf_text(0.4213) == "real-time factor 0.42 (simulated s per wall s)"
    assert rtf_text(37.4) == "real-time factor 37 (simulated s per wall s)"


@pytest.mark.unit
def test_the_per_step_code_line_once_per_command(capsys):
    log = _log_once()
    for _ in range(3):
        log("built fmus/X.fmu")
        log("per-step code: compiled (Cython 3)")
    assert capsys.readouterr().err.count("per-step code:") == 1
    quiet = _log_once(code=False)  # run prints it in its summary
    quiet("per-step code: compiled (Cython 3)")
    assert "per-step" not in capsys.readouterr().err


@pytest.mark.unit
def test_info_before_a_build_says_what_build_will_do(tmp_path, capsys):
    assert main(["info", "VgaActuator", "--fmu-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"not built yet (no {tmp_path / 'VgaActuator.fmu'})" in out
    assert f"`vga-fmu build VgaActuator -o {tmp_path}` builds it" in out
    assert "compil" in out or "pure-Python per-step code (" in out
    assert "not compiled (no C compiler or Cython at build time, or not built)" not in out


@pytest.mark.fmu
def test_build_out_dir_is_the_folder_for_fmi_3(tmp_path):
    p = subprocess.run([sys.executable, "-m", "vga_fmu", "build", "--fmi", "3", "-q", "-o", str(tmp_path / "x"),
                        "VgaKinematics"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "x" / "VgaKinematics.fmu").is_file() and not (tmp_path / "x" / "fmi3").exists()
    assert p.stdout.strip().splitlines() == ["validated 1 FMU(s): 0 problem(s)"]


@pytest.mark.unit
@pytest.mark.parametrize("cmd", ["run", "test", "build"])
def test_long_commands_take_verbose(cmd):
    sp = dict(_subparsers(make_parser()))[cmd]
    assert any("-v" in a.option_strings for a in sp._actions)


def _short(tmp_path, name="force_step"):
    import yaml

    doc = yaml.safe_load((SCEN / f"{name}.yaml").read_text())
    doc["simulation"]["stop_time"] = 0.02
    for m in doc.get("summary", {}).values():  # the metrics' windows inside the short run
        if isinstance(m, dict):
            m.pop("from", None)
            m.pop("to", None)
    doc.pop("expect", None)
    doc["expect"] = {"peak_force": {"min": 0.0, "reason": "a check for the test command to run"}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.mark.unit
def test_run_and_test_verbose_show_components_delays_and_metric_definitions(tmp_path, capsys):
    path = _short(tmp_path)
    assert main(["run", str(path), "-b", "direct", "-q", "--no-plots", "--out", str(tmp_path / "a")]) == 0
    plain = capsys.readouterr().out
    assert "components, in stepping order" not in plain and "max of kinematics.F_act" not in plain
    assert main(["run", str(path), "-b", "direct", "-q", "-v", "--no-plots", "--out", str(tmp_path / "b")]) == 0
    out = capsys.readouterr().out
    for needle in ("components, in stepping order (gauss-seidel):", "    kinematics   VgaKinematics, every 0.0004 s (x4)",
                   "connections and their delays:", "kinematics.F_act -> force.F_act: none",
                   "wall time: build and load", "max of kinematics.F_act over t = 0 .. 0.02 s"):
        assert needle in out, (needle, out)
    assert main(["test", str(path), "-b", "direct", "-q"]) == 0
    plain = capsys.readouterr().out
    assert "metrics:" not in plain and "PASS   expect.peak_force" in plain
    assert main(["test", str(path), "-b", "direct", "-q", "-v"]) == 0
    out = capsys.readouterr().out
    assert "  metrics:" in out and "max of kinematics.F_act" in out and "    PASS   expect.peak_force" in out
    assert "connections and their delays:" in out


@pytest.mark.unit
def test_sweep_quiet_prints_no_progress(tmp_path, capsys):
    import yaml

    spec = tmp_path / "kin.yaml"
    spec.write_text(yaml.safe_dump({"name": "kin", "point": "vga_fmu.sweep:kinematics_point",
                                    "grid": {"alpha_deg": [0.0, 15.0], "gamma_deg": [-30.0, 30.0]}}))
    assert main(["sweep", str(spec), "-q", "--workers", "1", "--out", str(tmp_path / "o")]) == 0
    cap = capsys.readouterr()
    assert cap.err == "", cap.err
    assert "(4 points: 4 run, 0 from cache)" in cap.out


@pytest.mark.fmu
def test_build_verbose_describes_each_fmu(tmp_path):
    import hashlib

    out = tmp_path / "x"
    p = subprocess.run([sys.executable, "-m", "vga_fmu", "build", "-v", "-o", str(out), "VgaKinematics"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    digest = hashlib.sha256((out / "VgaKinematics.fmu").read_bytes()).hexdigest()[:12]
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("  VgaKinematics.fmu: ")]
    assert len(line) == 1, p.stdout
    assert f"sha256 {digest}, FMI 2.0, per-step code: " in line[0] and line[0].endswith(", 0 validation problem(s)")


@pytest.mark.unit
def test_build_refuses_an_unknown_fmu_name_in_one_line(capsys):
    assert main(["build", "VgaSkyhook", "-o", "/nonexistent/never-written"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vga-fmu build: unknown FMU name(s) VgaSkyhook; known: VgaKinematics, ") and "Traceback" not in err
