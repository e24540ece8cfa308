"""Installed as users install it: ``pip install .`` (not editable) and a wheel built with ``python -m build``,
each in a fresh venv, build FMUs whose per-step code is the typed compiled one.

A non-editable install once left the ``.pxd`` out: the build compiled the ``.py`` without their C types
(untyped Python objects, ~20x slower) and still said "compiled". Here the installed package must carry
the ``.pxd``, its FMU build must say "compiled", ``vga-fmu info`` too, and the compiled ``Actuator`` must
be the C type its ``.pxd`` declares (a static extension type, not a class compiled from Python).

The fresh venv gets vga-fmu alone (``--no-deps``); its dependencies (fmpy, pythonfmu, Cython,
setuptools, ...) are this test environment's, put on its path by a ``.pth`` line, so that nothing of
this checkout (its editable install) is seen there. The Cython cache is a folder of the test's own.
"""

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from vga_fmu.compiled import MODULES  # one .pxd per compiled module

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.e2e

CHECK = r"""
import json, sys
from vga_fmu import compiled
import vga_fmu, vga_fmu.actuator as a
print(json.dumps({"file": vga_fmu.__file__, "status": compiled.status(), "actuator": a.__file__,
                  "static_type": not (a.Actuator.__flags__ & (1 << 9)),  # Py_TPFLAGS_HEAPTYPE: a Python class
                  "pxd": sorted(p.name for p in __import__("pathlib").Path(vga_fmu.__file__).parent.rglob("*.pxd"))}))
"""


def _venv(tmp_path, requirement):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # this environment's dependencies, after the venv's own site-packages (no .pth of it is processed)
    Path(site, "_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    out = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", str(requirement)], capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    return venv


def _env(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VGA_FMU_PURE_PYTHON", "VIRTUAL_ENV")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")  # compile afresh, as on a user's machine
    env["VGA_FMU_PYTHONS"] = ""  # this interpreter only: the other versions are tests/test_host_pythons.py's
    return env


def _installed_build_is_typed(tmp_path, venv):
    env, py = _env(tmp_path), venv / "bin" / "python"
    work = tmp_path / "work"
    work.mkdir()
    out = subprocess.run([str(venv / "bin" / "vga-fmu"), "build", "VgaActuator", "-o", "fmus"], cwd=work,
                         capture_output=True, text=True, env=env, timeout=1500)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert "per-step code: compiled (Cython" in out.stdout, out.stdout
    info = subprocess.run([str(venv / "bin" / "vga-fmu"), "info", "fmus/VgaActuator.fmu"], cwd=work,
                          capture_output=True, text=True, env=env, timeout=300)
    assert info.returncode == 0, info.stderr
    assert "per-step code: compiled (Cython" in info.stdout, info.stdout
    import json

    got = json.loads(subprocess.run([str(py), "-c", CHECK], cwd=work, capture_output=True, text=True, env=env,
                                    check=True, timeout=300).stdout.strip().splitlines()[-1])
    assert str(venv) in got["file"] and str(ROOT) not in got["file"], got["file"]
    assert len(got["pxd"]) == len(MODULES), got["pxd"]
    assert got["status"]["path"] == "compiled", got["status"]
    assert got["actuator"].endswith(".so") and got["static_type"], got


def test_pip_install_dot_runs_the_typed_compiled_code(tmp_path):
    if sys.prefix == sys.base_prefix:
        pytest.skip("needs a venv")
    _installed_build_is_typed(tmp_path, _venv(tmp_path, ROOT))


def test_a_wheel_from_python_m_build_runs_the_typed_compiled_code(tmp_path):
    pytest.importorskip("build")
    dist = tmp_path / "dist"
    out = subprocess.run([sys.executable, "-m", "build", "--wheel", "--outdir", str(dist), str(ROOT)],
                         cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    wheel = next(dist.glob("vga_fmu-*.whl"))
    import zipfile

    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
    assert sum(n.startswith("vga_fmu/") and n.endswith(".pxd") for n in names) == len(MODULES)
    assert not [n for n in names if n.endswith(".so")]  # nothing compiled of this checkout rides along
    _installed_build_is_typed(tmp_path, _venv(tmp_path, wheel))


def test_a_build_without_the_pxd_is_not_called_compiled(tmp_path, monkeypatch):
    """Without its .pxd the build compiles nothing (and says why); a manifest of an untyped compile is
    refused at import and by ``vga-fmu info``."""
    import json
    import shutil

    from vga_fmu import compiled
    from vga_fmu.fmi import cython_build

    pkg = tmp_path / "vga_fmu"
    shutil.copytree(Path(compiled.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.pxd"))
    monkeypatch.setattr(cython_build, "PACKAGE_DIR", pkg)
    monkeypatch.delenv(compiled.ENV_PURE, raising=False)
    files, note = cython_build.compiled_files(progress=lambda _m: None)
    assert files == [] and "pure Python" in note and "actuator.pxd" in note and "missing" in note, note
    manifest = {"abi": compiled.abi_tag(), "cython": "3", "sources": {}}  # an untyped build's manifest
    (pkg / compiled.MANIFEST).write_text(json.dumps(manifest))
    assert "without the .pxd" in compiled._why_not(str(pkg))
