"""Stale FMUs by content: an FMU whose bundled sources differ from the package's is rebuilt, whatever
the modification times say (``cp -p``, ``tar x``, ``rsync -t`` keep an edited file's old mtime).

Each case is a copy of a built FMU with one bundled source changed as an older or newer checkout would
have it, its mtime set an hour into the future (newer than every source, so that only the content can
tell), and is

* ``clear``: found stale (``is_stale``), and ``vga-fmu build`` rebuilds it (the CLI case);
* ``silent``: taken as up to date.

The control case (an unchanged copy) must be up to date.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

FUTURE = time.time() + 3600


def _doctored(src: Path, dst: Path, edit) -> None:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            out = edit(item.filename, data)
            if out is not None:
                zout.writestr(item, out)
    os.utime(dst, (FUTURE, FUTURE))


def _default_edit(name, data):
    if name == "resources/vga_fmu/parameters.py":
        return data.replace(b'_p("c_s", 1500.0,', b'_p("c_s", 1400.0,')  # an older default
    return data


CASES = {
    "parameters-default-edited": _default_edit,
    "kinematics-comment-added": lambda n, d: d + b"\n# edited\n" if n == "resources/vga_fmu/kinematics.py" else d,
    "bundled-module-missing": lambda n, d: None if n == "resources/vga_fmu/fmi/units.py" else d,
    "extra-bundled-module": lambda n, d: d,  # plus one module the package no longer has (below)
}


@pytest.fixture(scope="module")
def campaign(fmu_paths, tmp_path_factory):
    from vga_fmu.fmi.build import is_stale

    root = tmp_path_factory.mktemp("builds")
    src = Path(fmu_paths["VgaKinematics"])
    results = {}
    for cid, edit in CASES.items():
        d = root / cid
        d.mkdir()
        target = d / "VgaKinematics.fmu"
        _doctored(src, target, edit)
        if cid == "extra-bundled-module":
            with zipfile.ZipFile(target, "a") as z:
                z.writestr("resources/vga_fmu/old_module.py", b"x = 1\n")
            os.utime(target, (FUTURE, FUTURE))
        results[cid] = "clear" if is_stale(target, "VgaKinematics") else "silent"
    control = root / "control"
    control.mkdir()
    _doctored(src, control / "VgaKinematics.fmu", lambda n, d: d)
    results["control-unchanged"] = "clear" if not is_stale(control / "VgaKinematics.fmu", "VgaKinematics") \
        else "rebuilt needlessly"
    # the command line: `vga-fmu build` says up to date for none of them, and rebuilds the edited one
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "build", "VgaKinematics", "--out",
                        str(root / "parameters-default-edited")], capture_output=True, text=True, timeout=900)
    results["cli-build"] = "clear" if p.returncode == 0 and "built" in p.stdout and "up to date" not in p.stdout \
        else f"silent: {p.stdout[-300:]} {p.stderr[-500:]}"
    tried = len(results)
    clear = sum(v == "clear" for v in results.values())
    print(f"\nstale-build campaign: tried {tried} / clear {clear} / silent {tried - clear} / crash 0 / hang 0 / lost 0")
    return results


@pytest.mark.parametrize("cid", list(CASES) + ["control-unchanged", "cli-build"])
def test_staleness_by_content(campaign, cid):
    assert campaign[cid] == "clear", campaign[cid]


def test_the_built_fmus_bundle_the_package_sources(fmu_paths):
    from vga_fmu.fmi.build import bundle_differs

    for name, path in fmu_paths.items():
        assert not bundle_differs(Path(path)), name


# -- the FMU folder: a build that fails there is blamed on it; a folder that is not there is said so

def _scenario():
    from vga_fmu.cosim import load_scenario

    return load_scenario(Path(__file__).resolve().parent.parent / "scenarios" / "fig11_force_tracking.yaml")


def test_a_failed_build_names_the_fmu_folder_not_the_results(fmu_paths, tmp_path):
    """--fmu-dir on a folder where nothing can be written (a file's child here: root may write anywhere
    else) and that lacks the FMUs: the message named the results folder ("cannot write the results to
    OUT: Permission denied")."""
    (tmp_path / "notes.txt").write_text("mine")
    bad = tmp_path / "notes.txt" / "fmus"
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "run", str(Path(__file__).resolve().parent.parent /
                        "scenarios" / "fig11_force_tracking.yaml"), "--fmu-dir", str(bad), "--out",
                        str(tmp_path / "out"), "--no-plots", "--quiet", "--set", "simulation.stop_time=0.12"],
                       capture_output=True, text=True, timeout=600, cwd=str(tmp_path))
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr
    assert f"into the FMU folder {bad} (--fmu-dir)" in p.stderr, p.stderr
    assert "cannot write the results" not in p.stderr
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_a_missing_fmu_folder_is_said_in_one_line(fmu_paths, tmp_path, monkeypatch):
    import shutil

    from vga_fmu.cosim import locate
    from vga_fmu.fmi import build

    built = []

    def fake_build_all(out_dir, names, progress=print, **kw):  # copies of the built FMUs, as a build would
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        for n in names:
            shutil.copy2(fmu_paths[n], Path(out_dir) / f"{n}.fmu")
            built.append(n)
        return [Path(out_dir) / f"{n}.fmu" for n in names]

    monkeypatch.setattr(build, "build_all", fake_build_all)
    said: list = []
    typo = tmp_path / "fmsu"
    locate.locate_fmus(_scenario(), typo, progress=said.append)
    lines = [m for m in said if "does not exist" in m]
    assert len(lines) == 1 and str(typo) in lines[0] and "creating it" in lines[0], said
    assert built
    said.clear()
    locate.locate_fmus(_scenario(), typo, progress=said.append)  # there now: nothing to say
    assert not [m for m in said if "does not exist" in m]


# -- Python 3.12+: the compile needs setuptools, which such venvs do not carry

def test_pyproject_declares_what_the_compile_needs():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    deps = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml").read_text())["project"][
        "dependencies"]
    assert any(d.replace(" ", "").startswith(("setuptools>", "setuptools=", "setuptools;")) or d == "setuptools"
               for d in deps), deps
    assert any(d.startswith("cython") for d in deps)


def test_the_build_note_names_a_missing_setuptools(monkeypatch, tmp_path):
    import importlib.util

    from vga_fmu.fmi import cython_build

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "setuptools" else real(name, *a))
    monkeypatch.setattr(cython_build, "cache_root", lambda: tmp_path)  # nothing cached
    files, note = cython_build.compiled_files(progress=lambda _m: None)
    assert files == [] and "setuptools is not installed" in note and "pip install setuptools" in note, note
    assert "no C compiler" not in note


def test_the_build_note_names_the_cause_of_a_failed_compile():
    from vga_fmu.fmi.cython_build import _cause

    assert "setuptools" in _cause("Traceback ...\nModuleNotFoundError: No module named 'setuptools'")
    assert "C compiler" in _cause("error: command 'gcc' failed: No such file or directory")
    assert "C compiler" not in _cause("vga_fmu/drive.py:12:3: Cython error")


def test_a_build_after_loading_a_pure_python_fmu(tmp_path):
    """On the pure-Python path (Python 3.12+ without setuptools compiled nothing) an FMU loaded earlier
    has the same build id as the build that follows: pythonfmu's builder then found the loaded FMU's
    slave class, derived from the FMU's bundled Fmi2Slave, and said "No child class of Fmi2Slave found"."""
    script = ("import sys\nfrom pathlib import Path\nfrom fmpy import simulate_fmu\n"
              "simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=1e-3)\n"
              "from vga_fmu.fmi.build import build_one\n"
              "print(build_one('VgaKinematics', Path(sys.argv[2])))\n")
    pure = subprocess.run([sys.executable, "-c", "import sys; from pathlib import Path; from vga_fmu.fmi.build import "
                           "build_one; build_one('VgaKinematics', Path(sys.argv[1]))", str(tmp_path / "pure")],
                          capture_output=True, text=True, timeout=600, env=dict(os.environ, VGA_FMU_PURE_PYTHON="1"))
    assert pure.returncode == 0, pure.stderr[-2000:]
    p = subprocess.run([sys.executable, "-c", script, str(tmp_path / "pure" / "VgaKinematics.fmu"),
                        str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=600, cwd=str(tmp_path))
    assert p.returncode == 0, p.stderr[-2000:]
    assert (tmp_path / "out" / "VgaKinematics.fmu").is_file()
