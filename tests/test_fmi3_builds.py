"""FMI 3.0 builds are built once: a second run of an FMI 3.0 scenario builds nothing; the SSP export of an
FMI 3.0 scenario carries every component, the RoadProfile too, as FMI 3.0.

The FMI 3.0 bundle differs from the sources in one line (``fmi/target.py``: ``FMI_VERSION = 3``); the
staleness check once compared it with the source's ``FMI_VERSION = 2`` and rebuilt every FMU at every run.
"""

import hashlib
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree.ElementTree import fromstring

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.e2e


def _run(args, cwd):
    out = subprocess.run([sys.executable, "-m", "vga_fmu.cli", *args], cwd=cwd, capture_output=True, text=True,
                         timeout=1800)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    return out.stdout + out.stderr


def _built(text):
    """The build's progress lines ("built fmus/fmi3/X.fmu (FMI 3.0)")."""
    return [line for line in text.splitlines() if line.strip().startswith("built ")]


def _files(folder):
    return {p.name: (p.stat().st_mtime_ns, hashlib.sha1(p.read_bytes()).hexdigest()) for p in folder.glob("*.fmu")}


def test_fmi3_scenario_second_run_builds_nothing(tmp_path):
    fmus = tmp_path / "fmus"
    args = ["run", str(ROOT / "scenarios" / "fig11_force_tracking.yaml"), "--set", "*.fmi=3",
            "--fmu-dir", str(fmus), "--no-plots"]
    first = _run(args + ["--out", str(tmp_path / "r1")], tmp_path)
    built = _files(fmus / "fmi3")
    assert built and _built(first), first
    from vga_fmu.fmi.build import is_stale

    assert not [n for n in built if is_stale(fmus / "fmi3" / n, fmi=3)]
    second = _run(args + ["--out", str(tmp_path / "r2")], tmp_path)
    assert _files(fmus / "fmi3") == built  # not rewritten: same mtimes, same bytes
    assert not _built(second), second


def test_a_changed_source_still_makes_an_fmi3_build_stale(tmp_path):
    """The FMI 3.0 staleness compares the bundle with the sources as that build stages them: target.py with
    FMI_VERSION = 3 matches (and is what makes the FMI 2.0 staging differ), any other difference (a
    bundled source that is not the package's, with a new mtime: an edit kept by ``cp -p``) is stale."""
    from vga_fmu.fmi import build

    path = build.build_all(tmp_path, ["VgaKinematics"], progress=lambda _m: None, fmi=3)[0]
    assert not build.is_stale(path, fmi=3)
    assert build.bundle_differs(path, build.fmi_target(2).staged_bytes)  # FMI_VERSION = 3 in its target.py
    assert build.is_stale(path, fmi=2)
    edited = tmp_path / "edited" / path.name
    edited.parent.mkdir()
    with zipfile.ZipFile(path) as zin, zipfile.ZipFile(edited, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "resources/vga_fmu/kinematics.py":
                data += b"# edited\n"
            zout.writestr(info, data)
    assert not build.bundle_differs(path, build.fmi_target(3).staged_bytes)
    assert build.bundle_differs(edited, build.fmi_target(3).staged_bytes)
    assert build.is_stale(edited, fmi=3)


def test_export_ssp_with_fmi3_exports_every_component_as_fmi3(tmp_path):
    out = tmp_path / "qc.ssp"
    _run(["export-ssp", str(ROOT / "scenarios" / "quarter_car_iso8608_C.yaml"), "--set", "*.fmi=3",
          "--set", "simulation.stop_time=0.2", "--fmu-dir", str(tmp_path / "fmus"), "-o", str(out)], tmp_path)
    with zipfile.ZipFile(out) as z:
        fmus = [n for n in z.namelist() if n.endswith(".fmu")]
        assert "resources/RoadProfile.fmu" in fmus, fmus
        versions = {}
        for n in fmus:
            (tmp_path / "x.fmu").write_bytes(z.read(n))
            with zipfile.ZipFile(tmp_path / "x.fmu") as f:
                versions[n] = fromstring(f.read("modelDescription.xml")).get("fmiVersion")
    assert versions and set(versions.values()) == {"3.0"}, versions
