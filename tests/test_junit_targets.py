"""`vga-fmu test --junit` and `vga-fmu compare --junit` onto a folder or a device: one message, exit 2, the
node untouched (a rename over /dev/null as root would replace the device with a regular file)."""

import os
import stat
from pathlib import Path

import pytest

from vga_fmu.cli import main

ROOT = Path(__file__).resolve().parent.parent


def _targets(tmp_path):
    out = [tmp_path]
    if Path("/dev/null").exists() and stat.S_ISCHR(os.stat("/dev/null").st_mode):
        out.append(Path("/dev/null"))
    return out


def _ref(tmp_path) -> Path:
    p = tmp_path / "ref.csv"
    p.write_text("time,F_ref\n0.0,1.0\n0.001,2.0\n")
    return p


@pytest.mark.parametrize("which", ["folder", "device"])
def test_compare_junit_onto_a_folder_or_device_is_refused(tmp_path, capsys, which):
    targets = _targets(tmp_path)
    if which == "device" and len(targets) < 2:
        pytest.skip("/dev/null is not a character device here")
    target = targets[0] if which == "folder" else targets[1]
    before = os.stat(target)
    ref = _ref(tmp_path)
    assert main(["compare", str(ref), str(ref), "--rel-tol", "1e-4", "--junit", str(target)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and str(target) in err and "Traceback" not in err, err
    assert "folder" in err or "not a regular file" in err, err
    after = os.stat(target)
    assert stat.S_IFMT(after.st_mode) == stat.S_IFMT(before.st_mode) and after.st_ino == before.st_ino


def test_test_junit_onto_a_folder_is_refused_before_any_scenario_runs(tmp_path, capsys):
    scenario = ROOT / "scenarios" / "fig11_force_tracking.yaml"
    assert main(["test", str(scenario), "--junit", str(tmp_path)]) == 2
    out, err = capsys.readouterr()
    assert "a folder, not a regular file" in err and str(tmp_path) in err and "Traceback" not in err, err
    assert "fig11" not in out  # nothing ran
