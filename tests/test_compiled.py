"""Compiled per-step code and its pure-Python fallback (issue 11): the same sources, the same results.

The per-step modules (vga_fmu.compiled.MODULES) are compiled with Cython from the unchanged .py and
their .pxd (vga_fmu.fmi.cython_build); the package and every FMU fall back to the .py where the
compiled modules cannot be used. Both paths run here in fresh processes, side by side, and must
agree bit for bit on the Fig. 11 case and on a quarter car on a class C road, through the library
and through the FMU.
"""

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from vga_fmu import compiled
from vga_fmu.fmi import cython_build

ROOT = Path(__file__).resolve().parent.parent


def _fresh(code, *args, pure, cwd):
    env = {k: v for k, v in os.environ.items() if k != compiled.ENV_PURE}
    src = str(Path(compiled.__file__).resolve().parent.parent)  # this checkout's package
    env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    if pure:
        env[compiled.ENV_PURE] = "1"
    out = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True,
                         cwd=cwd, env=env, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def compiled_build(fmu_paths):
    """The compiled modules of this checkout (fmu_paths built the FMUs, which compiles them)."""
    files, note = cython_build.compiled_files(progress=lambda _m: None)
    if not files:
        if os.environ.get("CI"):
            pytest.fail(f"CI must test the compiled path: {note}")
        pytest.skip(note)
    return files


LIBRARY = """
import json, math, sys
from vga_fmu import compiled
from vga_fmu.actuator import Actuator
from vga_fmu.coupling import Coupled
from vga_fmu.vehicle import QuarterCar, QuarterCarParameters
from vga_fmu.vehicle.skyhook import Skyhook
from vga_fmu.vehicle.roadgen import GD_N0, Iso8608Harmonics, RoadSource
F0 = 350 * 9.81
act = Coupled(Actuator(), 2)
fig11 = []
for k in range(300):  # Fig. 11 at 1 ms, alpha a 2 Hz sine
    t = k * 1e-3
    u = (F0 + 200 * math.sin(2 * math.pi * 10 * t), 0.1 * math.sin(2 * math.pi * 2 * t))
    y = act.model.outputs(*u)
    act.step(u, 1e-3)
    fig11.append([repr(v) for v in y] + [repr(v) for v in act.get_state()])
car, a2, sky = Coupled(QuarterCar(QuarterCarParameters()), 2), Coupled(Actuator(), 2), Skyhook()
road = RoadSource(80 / 3.6, Iso8608Harmonics(GD_N0["C"], 300.0, seed=1))
qc = []
F = F0
for k in range(1000):  # the quarter car on class C at 80 km/h, 1 ms, Gauss-Seidel
    t = k * 1e-3
    z = road.z_r(t)
    yc = car.model.evaluate(F, z)
    F_ref = sky.F_ref(yc["v_s"], yc["travel"])
    F = a2.model.outputs(F_ref, yc["alpha"])[0]
    car.step((F, z), 1e-3)
    a2.step((F_ref, yc["alpha"]), 1e-3)
    sky.advance(yc["v_s"], yc["travel"], 1e-3)
    qc.append([repr(yc["a_s"]), repr(F), repr(a2.model.E_elec)])
print(json.dumps({"path": compiled.status()["path"], "fig11": fig11, "qc": qc,
                  "module": Actuator.__module__, "file": sys.modules["vga_fmu.actuator"].__file__}))
"""


def test_library_paths_agree_bit_for_bit(compiled_build, tmp_path):
    fast = _fresh(LIBRARY, pure=False, cwd=tmp_path)
    slow = _fresh(LIBRARY, pure=True, cwd=tmp_path)
    assert fast["path"] == "compiled" and fast["file"].endswith(compiled.abi_tag())
    assert slow["path"] == "python" and slow["file"].endswith("actuator.py")
    assert fast["fig11"] == slow["fig11"]
    assert fast["qc"] == slow["qc"]
    assert len({row[0] for row in fast["qc"]}) > 100  # the car really moves


FMU = """
import json, math, sys
import numpy as np
from fmpy import simulate_fmu
F0 = 350 * 9.81
t = np.arange(0, 0.3 + 5e-4, 1e-3)
sig = np.array([(x, F0 + 200 * math.sin(2 * math.pi * 10 * x), 0.1 * math.sin(2 * math.pi * 2 * x)) for x in t],
               dtype=[('time', float), ('F_ref', float), ('alpha', float)])
logs = []
r = simulate_fmu(sys.argv[1], stop_time=0.3, output_interval=1e-3, input=sig, debug_logging=True,
                 logger=lambda *a: logs.append(a[4].decode()))
outs = [n for n in r.dtype.names if n != 'time']
print(json.dumps({"rows": [[repr(float(r[n][k])) for n in outs] for k in range(len(r))],
                  "logs": [m for m in logs if 'per-step code' in m]}))
"""


def test_fmu_paths_agree_bit_for_bit_and_say_which_runs(compiled_build, fmu_paths, tmp_path):
    """The built VgaActuator in a fresh fmpy process: compiled by default, its pure-Python sources
    with VGA_FMU_PURE_PYTHON=1; the same outputs, and the instance logs which path it runs."""
    path = fmu_paths["VgaActuator"]
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    assert f"resources/vga_fmu/actuator{compiled.abi_tag()}" in names
    assert "resources/vga_fmu/actuator.py" in names and "resources/vga_fmu/actuator.pxd" in names
    fast = _fresh(FMU, path, pure=False, cwd=tmp_path)
    slow = _fresh(FMU, path, pure=True, cwd=tmp_path)
    assert fast["rows"] == slow["rows"]
    assert len(fast["logs"]) == 1 and "per-step code: compiled (Cython" in fast["logs"][0]
    assert len(slow["logs"]) == 1 and "per-step code: pure Python (VGA_FMU_PURE_PYTHON is set)" in slow["logs"][0]


def test_a_build_without_the_compiled_modules_gives_pure_fmus(fmu_paths, tmp_path):
    """An FMU built without compiled modules (no Cython, no C compiler) bundles only the sources,
    runs, and says why it is pure Python."""
    from vga_fmu.fmi.build import build_one

    path = build_one("VgaActuator", tmp_path, compiled=None)
    with zipfile.ZipFile(path) as z:
        assert not [n for n in z.namelist()
                    if n.startswith("resources/") and n.endswith((".so", ".pyd", compiled.MANIFEST))]
    got = _fresh(FMU, path, pure=False, cwd=tmp_path)
    assert "per-step code: pure Python (not compiled" in got["logs"][0]


def test_compiled_files_say_why_not(monkeypatch, tmp_path):
    monkeypatch.setenv(compiled.ENV_PURE, "1")
    files, note = cython_build.compiled_files(progress=lambda _m: None)
    assert files == [] and "VGA_FMU_PURE_PYTHON is set" in note
    monkeypatch.delenv(compiled.ENV_PURE)
    monkeypatch.setattr(cython_build, "cython_version", lambda: None)  # as without Cython
    files, note = cython_build.compiled_files(progress=lambda _m: None)
    assert files == [] and "Cython is not installed" in note


@pytest.mark.e2e  # a whole build without a compiler: 4 s
def test_a_failing_compiler_is_a_note_not_a_failed_build(monkeypatch, tmp_path):
    pytest.importorskip("Cython")
    monkeypatch.delenv(compiled.ENV_PURE, raising=False)
    monkeypatch.setattr(cython_build, "cache_root", lambda: tmp_path / "cache")
    monkeypatch.setenv("CC", "false")  # a C compiler that always fails
    monkeypatch.setenv("LDSHARED", "false")
    files, note = cython_build.compiled_files(progress=lambda _m: None)
    assert files == [] and "compiling failed" in note
    assert not (tmp_path / "cache").exists() or not any((tmp_path / "cache").rglob(compiled.MANIFEST))


def test_stale_or_foreign_compiled_modules_are_not_used(compiled_build, tmp_path):
    """A source edited after the build, or modules built for another interpreter: the sources run."""
    pkg = tmp_path / "vga_fmu"
    shutil.copytree(Path(compiled.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for f in compiled_build:
        shutil.copy2(f, pkg / f.name)
    assert compiled._why_not(str(pkg)) is None
    drive = pkg / "drive.py"
    drive.write_text(drive.read_text() + "\n# edited\n")
    assert "drive.py or drive.pxd changed after the build" in compiled._why_not(str(pkg))
    drive.write_text(drive.read_text().replace("\n# edited\n", ""))
    assert compiled._why_not(str(pkg)) is None
    info = json.loads((pkg / compiled.MANIFEST).read_text())
    (pkg / compiled.MANIFEST).write_text(json.dumps(dict(info, abi=".cpython-399-other.so",
                                                         abis={".cpython-399-other.so": info["cython"]})))
    assert "compiled for .cpython-399-other.so" in compiled._why_not(str(pkg))


def test_vga_fmu_info_says_which_path_an_fmu_runs(compiled_build, fmu_paths, tmp_path, capsys, monkeypatch):
    from vga_fmu.cli import main
    from vga_fmu.fmi.build import build_one

    assert main(["info", str(fmu_paths["VgaActuator"])]) == 0
    assert f"per-step code: compiled (Cython" in capsys.readouterr().out
    monkeypatch.setenv(compiled.ENV_PURE, "1")
    assert main(["info", str(fmu_paths["VgaActuator"])]) == 0
    assert "per-step code: pure Python here (VGA_FMU_PURE_PYTHON is set" in capsys.readouterr().out
    monkeypatch.delenv(compiled.ENV_PURE)
    pure = build_one("VgaKinematics", tmp_path, compiled=None)
    assert main(["info", str(pure)]) == 0
    assert "per-step code: pure Python (the FMU was built without compiled modules)" in capsys.readouterr().out


VEHICLE = """
import json, math, sys
from vga_fmu import compiled
from vga_fmu.coupling import Coupled
from vga_fmu.vehicle.full_car import CORNERS, FullCar
from vga_fmu.vehicle.suspension import FullCarControl
rows = []
for ride_model in (False, True):  # the modal skyhook and the LQR of (C7)
    car, ctl = Coupled(FullCar(), 10), FullCarControl(ride_model=ride_model)
    F = [ctl.F_nom] * 4
    for k in range(600):  # the car on a rough road at 1 ms, the controller closing the loop (Gauss-Seidel)
        t = k * 1e-3
        z = [0.02 * math.sin(2 * math.pi * (1.3 + 0.7 * j) * t + j) for j in range(4)]
        y = car.model.evaluate(F, z, a_x=0.5 * math.sin(t), a_y=1.0 * math.sin(2 * t))
        tr, rt = [y[f"travel_{c}"] for c in CORNERS], [y[f"travel_rate_{c}"] for c in CORNERS]
        args = (y["v_z"], y["pitch_rate"], y["roll_rate"], tr, 0.5 * math.sin(t), 1.0 * math.sin(2 * t), rt,
                (y["z"], y["pitch"], y["roll"]), z)
        F = ctl.F_ref(*args)
        ctl.advance(*args[:6], 1e-3, *args[6:])
        car.step((*F, *z, 0.5 * math.sin(t), 1.0 * math.sin(2 * t)), 1e-3)
        rows.append([v.hex() for v in list(y.values()) + F + car.get_state() + ctl.get_state()])
mods = {m: sys.modules["vga_fmu." + m].__file__ for m in ("vehicle.full_car", "vehicle.suspension")}
static = [not (c.__flags__ & (1 << 9)) for c in (FullCar, FullCarControl)]  # Py_TPFLAGS_HEAPTYPE: a Python class
print(json.dumps({"path": compiled.status()["path"], "rows": rows, "files": mods, "static": static}))
"""

BUNDLED = """
import json, sys
import numpy as np
from fmpy import simulate_fmu
t = np.arange(0, 0.2 + 5e-4, 1e-3)
sig = np.array([(x, 3400 + 300 * np.sin(30 * x), 0.01 * np.sin(20 * x)) for x in t],
               dtype=[('time', float), ('F_act_FL', float), ('z_r_FL', float)])
r = simulate_fmu(sys.argv[1], stop_time=0.2, output_interval=1e-3, input=sig)
files = {n: getattr(m, "__file__", "") for n, m in sys.modules.items() if n.endswith(".vehicle.full_car")}
print(json.dumps({"rows": [[float(r[n][k]).hex() for n in r.dtype.names] for k in range(len(r))], "files": files}))
"""


def test_the_full_car_and_its_controller_run_compiled_and_agree_bit_for_bit(compiled_build, fmu_paths, tmp_path):
    """The vehicle subpackage's per-step modules (vehicle.full_car, vehicle.suspension) are compiled too: in
    the library their classes are the C types of their .pxd, and both controller laws give, closing the
    loop over the car, the same outputs and states as the .py; the FullCar FMU bundles them under its
    private package and runs them, and with VGA_FMU_PURE_PYTHON=1 their sources, to the same bits."""
    fast = _fresh(VEHICLE, pure=False, cwd=tmp_path)
    slow = _fresh(VEHICLE, pure=True, cwd=tmp_path)
    assert fast["path"] == "compiled" and all(f.endswith(compiled.abi_tag()) for f in fast["files"].values())
    assert fast["static"] == [True, True]
    assert slow["path"] == "python" and all(f.endswith(".py") for f in slow["files"].values())
    assert slow["static"] == [False, False]
    assert fast["rows"] == slow["rows"]
    assert len({row[1] for row in fast["rows"]}) > 500  # the body really moves
    path = fmu_paths["FullCar"]
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    assert f"resources/vga_fmu/vehicle/full_car{compiled.abi_tag()}" in names
    assert "resources/vga_fmu/vehicle/full_car.pxd" in names
    f_fast = _fresh(BUNDLED, path, pure=False, cwd=tmp_path)
    f_slow = _fresh(BUNDLED, path, pure=True, cwd=tmp_path)
    assert [n.split(".", 1)[0] != "vga_fmu" for n in f_fast["files"]] == [True]  # the private package only
    assert all(f.endswith(compiled.abi_tag()) for f in f_fast["files"].values()), f_fast["files"]
    assert all(f.endswith("full_car.py") for f in f_slow["files"].values()), f_slow["files"]
    assert f_fast["rows"] == f_slow["rows"]
