"""FMI 3.0 builds (pythonfmu3) of every FMU, from the same definitions as the FMI 2.0 builds.

The FMI 3.0 FMUs in fmus/fmi3/ must pass fmpy's FMI 3 validation, expose the FMI 2.0 build's
interface (names, value references, units, ranges, starts, descriptions, dependencies) plus
FMI 3.0's independent ``time``, and give the same numbers bit for bit: per FMU through fmpy, and
in the master on Fig. 11, the quarter car and the full car, also with FMI 2.0 and 3.0 mixed in
one scenario. The guarantees of the FMI 2.0 builds hold: any number of FMUs per process beside
a host's own ``vga_fmu`` (fresh processes with only fmpy imported), FMU state get/set and
serialisation, a refused NaN or out-of-range input (error status with the logged reason, state
kept), and the exit guard (pythonfmu3's binary has pythonfmu 0.7's exit-time use after free).
"""

import json
import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from test_fmu_isolation import BUILD_AFTER_LOADING, HOST_WITH_OWN_PACKAGE, SEQUENCE, _run

from vga_fmu.fmi.build import build_all
from vga_fmu.fmi.models import FMU_MODULES

ROOT = Path(__file__).resolve().parent.parent
NAMES = list(FMU_MODULES)
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def fmu3_paths(fmu_paths) -> dict:
    """Contract name -> path of the FMI 3.0 build in fmus/fmi3/ (rebuilt if missing or stale)."""
    from conftest import build_lock  # parallel workers: one builds, the others wait (tests/conftest.py)

    with build_lock("fmi3"):
        paths = build_all(Path(fmu_paths[NAMES[0]]).parent / "fmi3", progress=lambda _msg: None, fmi=3)
    return dict(zip(FMU_MODULES, paths))


def _md(path):
    from fmpy import read_model_description

    return read_model_description(str(path), validate=False)


def _row(v):
    # pythonfmu 0.7 writes a start to 16 significant digits (the FMI 3.0 build has the double itself:
    # test_start_values_are_the_exact_doubles), so starts compare to 15
    start = v.start if v.start is None else float(f"{float(v.start):.15g}") if v.type in ("Real", "Float64") \
        else str(v.start).lower()
    return (v.name, v.valueReference, v.causality, v.variability, v.unit, v.min, v.max, v.description, start)


def test_every_fmi3_build_validates_and_has_the_fmi2_interface(fmu_paths, fmu3_paths):
    from fmpy.validation import validate_fmu

    for name in NAMES:
        path = fmu3_paths[name]
        assert validate_fmu(str(path)) == [], name
        md2, md3 = _md(fmu_paths[name]), _md(path)
        assert md3.fmiVersion == "3.0" and md3.coSimulation.modelIdentifier == name
        cs = md3.coSimulation
        assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize
        vars3 = [v for v in md3.modelVariables if v.causality != "independent"]
        assert [_row(v) for v in vars3] == [_row(v) for v in md2.modelVariables], name
        assert {v.type for v in vars3} <= {"Float64", "Boolean"}
        assert [("Float64" if v.type == "Real" else v.type) for v in md2.modelVariables] == [v.type for v in vars3]
        time = [v for v in md3.modelVariables if v.causality == "independent"]
        assert [(v.name, v.unit, v.valueReference) for v in time] == [("time", "s", len(vars3))]
        deps = lambda md: [(u.variable.name, None if u.dependencies is None else [d.name for d in u.dependencies])
                           for u in md.outputs]
        assert deps(md3) == deps(md2), name
        assert [u.variable.name for u in md3.initialUnknowns] == [u.variable.name for u in md2.outputs]
        assert md3.defaultExperiment.stepSize == md2.defaultExperiment.stepSize
        with zipfile.ZipFile(path) as z:  # the same bundle and compiled modules, switched to FMI 3.0
            names = set(z.namelist())
            assert "FMI_VERSION = 3\n" in z.read("resources/vga_fmu/fmi/target.py").decode()
        with zipfile.ZipFile(fmu_paths[name]) as z:
            bundle2 = {n for n in z.namelist() if n.startswith("resources/vga_fmu/")}
            assert "FMI_VERSION = 2\n" in z.read("resources/vga_fmu/fmi/target.py").decode()
        assert bundle2 == {n for n in names if n.startswith("resources/vga_fmu/")}, name
        assert f"binaries/x86_64-linux/{name}.so" in names


def test_start_values_are_the_exact_doubles(fmu3_paths):
    """pythonfmu3 writes 16 significant digits; the completed description has the doubles themselves."""
    from vga_fmu.fmi.build import slave_class

    for name in ("VgaActuator", "FullCar"):
        starts = {r["name"]: r["start"] for r in slave_class(name).interface() if r["start"] is not None}
        for v in _md(fmu3_paths[name]).modelVariables:
            if v.type == "Float64" and v.name in starts:
                assert float(v.start) == starts[v.name], v.name


SAME_NUMBERS = """
import json, sys
from fmpy import simulate_fmu
fmu2, fmu3 = sys.argv[1], sys.argv[2]
r2 = simulate_fmu(fmu2, stop_time=0.05, output_interval=1e-3)
r3 = simulate_fmu(fmu3, stop_time=0.05, output_interval=1e-3)
outs = [c for c in r2.dtype.names if c != 'time']
print(json.dumps({'same': all((r2[c] == r3[c]).all() for c in outs), 'n': len(r2),
                  'private': sorted({k.split('.')[0] for k in sys.modules if k.startswith('_vga_fmu_')})}))
"""


@pytest.mark.parametrize("name", ["VgaActuator", "QuarterCar", "FullCar", "FullCarController"])
def test_fmi2_and_fmi3_builds_give_the_same_numbers_in_one_process(fmu_paths, fmu3_paths, tmp_path, name):
    """Both builds of one FMU in one plain fmpy process: every output bit for bit equal, each build
    under its own private package."""
    got = _run(SAME_NUMBERS, tmp_path, fmu_paths[name], fmu3_paths[name])
    assert got["same"] and got["n"] == 51
    assert len(got["private"]) == 2 and sum(p.endswith("_fmi3") for p in got["private"]) == 1, got


def test_fmi3_build_on_its_pure_python_sources_gives_the_compiled_numbers(fmu_paths, fmu3_paths, tmp_path):
    """VGA_FMU_PURE_PYTHON=1: the FMI 3.0 build runs its .py sources, with the numbers of the
    compiled FMI 2.0 build bit for bit."""
    code = SAME_NUMBERS.replace("r3 = simulate_fmu(fmu3,", "import os; os.environ['VGA_FMU_PURE_PYTHON'] = '1'\n"
                                "r3 = simulate_fmu(fmu3,")  # read when the FMI 3.0 bundle loads
    got = _run(code, tmp_path, fmu_paths["VgaActuator"], fmu3_paths["VgaActuator"])
    assert got["same"] and got["n"] == 51
    assert sorted(p.rsplit("_", 2)[-2:] == ["fmi3", "py"] for p in got["private"]) == [False, True], got


def test_every_fmi3_fmu_one_after_another_in_one_process(fmu3_paths, tmp_path):
    """As for the FMI 2.0 builds (test_fmu_isolation): every FMI 3.0 FMU, then all in reverse order,
    in one fmpy process, each extraction folder deleted after its run; one private package."""
    got = _run(SEQUENCE, tmp_path, fmu3_paths[NAMES[0]].parent, ",".join(NAMES))
    for n in NAMES:
        first, second = got["res"][n]
        assert first == second, n
    assert got["host_vga_fmu"] is False
    assert len(got["private"]) == 1 and got["private"][0].endswith("_fmi3"), got["private"]


def test_fmi3_fmus_beside_a_host_that_imported_another_vga_fmu(fmu3_paths, tmp_path):
    fake = tmp_path / "hostlib" / "vga_fmu"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("WHO = 'host'\n")
    for mod in ("kinematics", "actuator", "parameters", "coupling", "control", "drive", "fmi"):
        (fake / f"{mod}.py").write_text("raise ImportError('the host copy must not be used')\n")
    got = _run(HOST_WITH_OWN_PACKAGE, tmp_path, fmu3_paths[NAMES[0]].parent, extra_path=tmp_path / "hostlib")
    assert got["host"] == "host" and got["host_modules"] == ["vga_fmu"]
    assert got["F_act"] == pytest.approx(350 * 9.81, rel=1e-9)


def test_an_fmi3_build_after_loading_an_fmi3_fmu_uses_the_installed_pythonfmu3(fmu3_paths, tmp_path):
    """As test_fmu_isolation's case for pythonfmu: a process that ran an FMI 3.0 FMU has its
    bundled pythonfmu3 in sys.modules; an FMI 3.0 build there takes the installed one."""
    code = (BUILD_AFTER_LOADING.replace("pythonfmu", "pythonfmu3")
            .replace("Path(sys.argv[2]))", "Path(sys.argv[2]), fmi=3)")
            .replace("binaries/linux64/", "binaries/x86_64-linux/").replace("fmi2slave.py", "fmi3slave.py"))
    got = _run(code, tmp_path, fmu3_paths["VgaKinematics"], tmp_path / "out")
    assert "/resources/pythonfmu3/" in got["bundled"]  # the situation is real
    assert "/resources/" not in got["now"] and got["binary"] and got["package"]


HOST3 = """
import json, math, sys
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
path = sys.argv[1]
md, folder = read_model_description(path), extract(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
logs = []
def log(env, status, cat, msg):
    logs.append((status, msg.decode()))
outs = [vr[n] for n in ('F_act', 'E_elec', 'U', 'gamma')]
res = {}
fmus = []
for k in range(6):  # several instances one after another, in one process
    f = FMU3Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=f'act{k}')
    f.instantiate(loggingOn=True, logMessage=log)
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    fmus.append(f)
f = fmus[-1]
t, h = 0.0, 1e-3
for i in range(20):
    f.setFloat64([vr['F_ref']], [3433.5 + 200.0 * math.sin(20 * math.pi * t)])
    f.doStep(t, h); t += h
state = f.getFMUState()
blob = f.serializeFMUState(state)
ref = []
for i in range(20):
    f.setFloat64([vr['F_ref']], [3433.5 + 200.0 * math.sin(20 * math.pi * t)])
    f.doStep(t + i * h, h); ref.append(f.getFloat64(outs))
f.setFMUState(f.deserializeFMUState(blob))
again = []
for i in range(20):
    f.setFloat64([vr['F_ref']], [3433.5 + 200.0 * math.sin(20 * math.pi * t)])
    f.doStep(t + i * h, h); again.append(f.getFloat64(outs))
res['state_round_trip'] = again == ref
res['time'] = f.getFloat64([vr['time']])[0]
before = f.getFloat64(outs)
# bad input: NaN and out of range; the step is refused with the reason, state and outputs kept
for bad in (float('nan'), 1.0):
    logs.clear()
    f.setFloat64([vr['alpha']], [bad])
    try:
        f.doStep(t + 20 * h, h)
        res.setdefault('refused', []).append(None)
    except FMICallException as e:
        res.setdefault('refused', []).append(e.status)
    res.setdefault('reasons', []).append([m for s, m in logs if s >= 3])
res['kept'] = f.getFloat64(outs) == before and all(math.isfinite(x) for x in before)
f.setFloat64([vr['alpha']], [0.0])
f.doStep(t + 20 * h, h)
res['recovers'] = all(math.isfinite(x) for x in f.getFloat64(outs))
# a state of another FMU is refused at the next step, the instance keeps its own
try:
    f.setFMUState(f.deserializeFMUState(b'{"fmu": "QuarterCar", "format": 1}'))
    f.doStep(t + 21 * h, h)
    res['foreign'] = None
except FMICallException as e:
    res['foreign'] = e.status
for g in fmus:
    g.terminate()
    g.freeInstance()
print(json.dumps(res))
"""


def test_fmi3_state_bad_input_and_many_instances_as_a_third_party(fmu3_paths, tmp_path):
    """VgaActuator (FMI 3.0) in a fresh fmpy process: six instances; state get, serialise, set
    resumes bit for bit; a NaN and an out-of-range alpha each make the next fmi3DoStep return
    fmi3Discard with the reason logged, the outputs kept finite; a foreign state is refused."""
    got = _run(HOST3, tmp_path, fmu3_paths["VgaActuator"])
    assert got["state_round_trip"] is True
    assert got["time"] == pytest.approx(0.04, abs=1e-15)  # the end of the last step taken
    assert got["refused"] == [2, 2], got  # fmi3Discard, as the FMI 2.0 build's fmi2Discard
    assert "alpha = nan is not finite" in " ".join(got["reasons"][0])
    assert "outside its range" in " ".join(got["reasons"][1])
    assert got["kept"] and got["recovers"]
    assert got["foreign"] == 2


def _run_scenario(name, stop, fmi3=None, **over):
    from vga_fmu.cosim import run_scenario

    overrides = {"simulation.stop_time": stop, **over}
    if fmi3 == "all":
        overrides["*.fmi"] = 3
    elif fmi3:
        overrides.update({f"{c}.fmi": 3 for c in fmi3})
    return run_scenario(SCENARIOS / name, overrides=overrides, fmu_dir=ROOT / "fmus", plots=False)


@pytest.mark.parametrize("scenario, stop, mixed", [
    ("fig11_force_tracking.yaml", 0.2, ("drive", "kinematics")),
    pytest.param("quarter_car_bump.yaml", 0.1, ("actuator", "car"), marks=pytest.mark.e2e),  # 4 s
    pytest.param("full_car_bump_left.yaml", 0.05, ("car", "ctl", "vga_FL", "em_RR"), marks=pytest.mark.e2e),  # 9 s
])
def test_master_fmi2_fmi3_and_mixed_agree_bit_for_bit(fmu_paths, fmu3_paths, scenario, stop, mixed):
    r2 = _run_scenario(scenario, stop)
    assert set(mixed) <= set(r2.summary["components"])
    r3 = _run_scenario(scenario, stop, "all")
    rm = _run_scenario(scenario, stop, mixed)
    assert all("/fmi3/" in c["fmu"] for c in r3.summary["components"].values() if c["fmu"].endswith(".fmu"))
    assert {n for n, c in rm.summary["components"].items() if "/fmi3/" in c["fmu"]} == set(mixed)
    assert len(r2.data) > 10
    for col in r2.data.dtype.names:
        assert np.array_equal(r2.data[col], r3.data[col]), col
        assert np.array_equal(r2.data[col], rm.data[col]), col
    assert r2.metrics == r3.metrics == rm.metrics


def test_master_names_the_fmi3_component_and_its_reason_on_bad_input(fmu3_paths):
    from vga_fmu.cosim.component import CosimError

    with pytest.raises(CosimError) as e:
        _run_scenario("fig11_force_tracking.yaml", 0.2, "all", **{"inputs.kinematics.alpha": 2.0})
    text = str(e.value)
    assert "fmi3DoStep" in text and "outside its range" in text, text


def test_scenario_fmi_key_is_checked():
    from vga_fmu.cosim.scenario import load_scenario
    from vga_fmu.cosim.problems import ScenarioError

    sc = load_scenario(SCENARIOS / "fig11_force_tracking.yaml", overrides={"drive.fmi": 3})
    assert sc.components["drive"].fmi == 3 and sc.components["kinematics"].fmi == 2
    with pytest.raises(ScenarioError, match=r"components\.drive\.fmi.*must be 2 .* or 3"):
        load_scenario(SCENARIOS / "fig11_force_tracking.yaml", overrides={"drive.fmi": 4})


EXIT_CHILD = """
import sys
from fmpy import simulate_fmu
r = simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=1e-3)
print('done', len(r), flush=True)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux") or shutil.which("gdb") is None
                    or shutil.which("nm") is None, reason="the defect and the guard are Linux-only; needs gdb, nm")
@pytest.mark.e2e  # two runs under gdb: 3 s
def test_pythonfmu3_has_the_exit_defect_and_the_guard_covers_it(fmu3_paths, tmp_path):
    """pythonfmu3 keeps pythonfmu 0.7's static ``pyState`` reset from a library destructor: without
    the guard the exit-time ``finalizePythonInterpreter`` finds the freed control block (the stale
    release); the FMI 3.0 FMUs install the guard as the FMI 2.0 ones do, and it finds them."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("repro", ROOT / "tools" / "upstream" / "libcosim_exit" / "repro.py")
    repro = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(repro)
    path = fmu3_paths["VgaKinematics"]
    with zipfile.ZipFile(path) as z:
        so = z.extract("binaries/x86_64-linux/VgaKinematics.so", tmp_path)
    syms = dict(reversed(line.split()[::2]) for line in subprocess.run(
        ["nm", "--defined-only", so], capture_output=True, text=True, check=True).stdout.splitlines()
        if len(line.split()) == 3)
    delta = int(syms["_ZN12_GLOBAL__N_17pyStateE"], 16) - int(syms["finalizePythonInterpreter"], 16)
    (tmp_path / "exit.gdb").write_text(repro.GDB_SCRIPT.format(delta=delta))
    (tmp_path / "child.py").write_text(EXIT_CHILD)
    result = {}
    for guard in ("0", "1"):
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        env["VGA_FMU_EXIT_GUARD"] = guard
        out = subprocess.run(["gdb", "-q", "-batch", "-nx", "-x", str(tmp_path / "exit.gdb"), "--args",
                              sys.executable, str(tmp_path / "child.py"), str(path)],
                             capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
        assert "done 11" in out.stdout, out.stdout[-2000:] + out.stderr[-2000:]
        result[guard] = repro.gdb_exit_check(out.stdout)
    calls, stale = result["0"]
    assert calls >= 1 and stale == calls, result  # the defect, as in pythonfmu 0.7
    calls, stale = result["1"]
    assert calls >= 1 and stale == 0, result  # the guard emptied pyState before exit


def test_exit_guard_finds_fmi3_binaries(fmu3_paths, tmp_path):
    code = (
        "import json, sys\n"
        "from fmpy import simulate_fmu\n"
        "import importlib.util\n"
        "spec = importlib.util.spec_from_file_location('vga_exit_guard', sys.argv[2])\n"
        "g = importlib.util.module_from_spec(spec)\n"
        "spec.loader.exec_module(g)\n"
        "before = g.pythonfmu_binaries()\n"
        "simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=1e-3)\n"
        "found = g.pythonfmu_binaries()\n"
        "print(json.dumps({'before': before, 'found': [p.rsplit('/', 1)[-1] for p in found],"
        " 'released': len(g.release())}))\n"
    )
    got = _run(code, tmp_path, fmu3_paths["Skyhook"], ROOT / "src" / "vga_fmu" / "fmi" / "exit_guard.py")
    assert got["before"] == [] and got["found"] == ["Skyhook.so"] and got["released"] == 1


def _fmusim():
    """The Reference-FMUs' C fmusim (FMI 1/2/3), from VGA_FMU_FMUSIM or PATH; None if absent."""
    path = os.environ.get("VGA_FMU_FMUSIM") or shutil.which("fmusim")
    return path if path and os.access(path, os.X_OK) else None


@pytest.mark.skipif(_fmusim() is None, reason="no Reference-FMUs fmusim (set VGA_FMU_FMUSIM; build recipe in "
                    "docs/vehicle-integration.md, section 9)")
def test_reference_fmusim_runs_the_fmi3_build(fmu_paths, fmu3_paths, tmp_path):
    """The Reference-FMUs' C fmusim, a C host with the environment docs/vehicle-integration.md
    gives, runs the FMI 3.0 VgaActuator on Fig. 11 (1 s at 1 ms) with the numbers of the FMI 2.0
    build under fmpy (to the 16 digits fmusim's CSV has) and exits with 0."""
    from fmpy import simulate_fmu
    from test_c_host import libpython

    lib = libpython()
    if lib is None:
        pytest.skip("no shared libpython")
    rows = ["time,F_ref,alpha"] + [f"{k * 1e-3!r},{350 * 9.81 + 200 * math.sin(2 * math.pi * 10 * k * 1e-3)!r},0.0"
                                   for k in range(1001)]
    (tmp_path / "in.csv").write_text("\n".join(rows) + "\n")
    env = {"PATH": "/usr/bin:/bin", "LD_PRELOAD": str(lib), "PYTHONHOME": sys.base_prefix}
    out = subprocess.run([_fmusim(), "--interface-type", "cs", "--stop-time", "1", "--output-interval", "0.001",
                          "--input-file", "in.csv", "--output-file", "out.csv", str(fmu3_paths["VgaActuator"])],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    got = np.genfromtxt(tmp_path / "out.csv", delimiter=",", names=True)
    inp = np.genfromtxt(tmp_path / "in.csv", delimiter=",", names=True)
    ref = simulate_fmu(str(fmu_paths["VgaActuator"]), stop_time=1.0, output_interval=1e-3, input=inp)
    assert len(got) == len(ref) == 1001
    for col in ("F_act", "E_elec", "U", "I", "gamma"):
        assert np.allclose(got[col], ref[col], rtol=1e-14, atol=1e-12), col
    assert got["F_act"][-1] == pytest.approx(3423.016937, abs=1e-6)
    assert got["E_elec"][-1] == pytest.approx(421.139233, abs=1e-6)


@pytest.mark.e2e  # every behaviour check on twelve FMUs: 9 s
def test_vga_fmu_check_runs_on_the_fmi3_builds(fmu3_paths, tmp_path):
    """The contract checks hold the FMI 3.0 builds too: every interface check on all twelve, the
    behaviour checks on VgaActuator (through fmpy's FMU3Slave), and the contract they claim."""
    import subprocess
    import sys
    import xml.etree.ElementTree as ET

    junit = tmp_path / "fmi3.xml"
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", "--quick", *map(str, fmu3_paths.values())],
                       cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0, p.stdout[-4000:]
    assert "claims no contract" not in p.stdout
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", "-v", str(fmu3_paths["VgaActuator"]),
                        "--junit", str(junit)], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    assert p.returncode == 0, p.stdout[-4000:]
    for name in ("behaviour.static_hold", "behaviour.fig11_tracking", "behaviour.state_restore",
                 "behaviour.input_range.alpha", "behaviour.step_warning"):
        assert f"PASS   {name}" in p.stdout
    root = ET.parse(junit).getroot()
    assert root.get("failures") == "0" and root.get("errors") == "0" and int(root.get("tests")) > 60
