"""Standalone FMUs (``vga-fmu build --standalone``): FMUs that carry their own Python runtime.

Tested as a vehicle tool would use them: a plain C host (tests/c_host/multi_host.c) in a mount
namespace that hides every Python install, libpython and virtual environment of the machine,
with an empty environment; results compared with the ordinary build stepped by fmpy on the
same inputs. Also in a Python host (fmpy in this interpreter: the FMU must use it, never start
its own), fmpy validation, ``vga-fmu check``, size and reproducibility. The loader's refusals
(no runtime, no standard library) are fast tests of the compiled loader alone.
"""

from __future__ import annotations

import glob
import math
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

HERE = Path(__file__).parent
MULTI_HOST_C = HERE / "c_host" / "multi_host.c"
ROOT = HERE.parent
H, N, FREQ = 1e-3, 300, 10.0
#: per FMU: inputs as (name, offset, amplitude of the sine at FREQ) - the Fig. 11 force reference
INPUTS = {
    "VgaActuator": [("F_ref", 350 * 9.81, 200.0), ("alpha", 0.0, 0.0)],
    "FullCar": [(f"F_act_{c}", 3433.5, 150.0) for c in ("FL", "FR", "RL", "RR")]
    + [(f"z_r_{c}", 0.0, 0.005) for c in ("FL", "FR", "RL", "RR")] + [("a_x", 0.0, 0.0), ("a_y", 0.0, 0.0)],
    "FullCarController": [("v_z", 0.0, 0.1), ("pitch_rate", 0.0, 0.05), ("roll_rate", 0.0, 0.05)]
    + [(f"travel_{c}", 0.0, 0.01) for c in ("FL", "FR", "RL", "RR")] + [("a_x", 0.0, 0.0), ("a_y", 0.0, 0.0)],
}

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="standalone FMUs are Linux x86_64")


def c_compiler():
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return shutil.which(cc)
    return None


@pytest.fixture(scope="module")
def multi_host(tmp_path_factory):
    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler")
    exe = tmp_path_factory.mktemp("chost") / "multi_host"
    r = subprocess.run([cc, "-O1", "-Wall", "-o", str(exe), str(MULTI_HOST_C), "-ldl", "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return exe


# ---------------------------------------------------------------- the loader alone (fast)

@pytest.fixture(scope="module")
def loader(tmp_path_factory):
    from vga_fmu.fmi.standalone import StandaloneError, compile_loader

    try:
        return compile_loader(tmp_path_factory.mktemp("loader") / "Model.so")
    except StandaloneError as e:
        pytest.skip(str(e))


def _fake_fmu(tmp_path, loader, runtime: bool):
    """An FMU folder with the loader as its binary; a runtime folder with libpython but no stdlib."""
    from vga_fmu.fmi.standalone import libpython

    binary = tmp_path / "binaries" / "linux64" / "Model.so"
    binary.parent.mkdir(parents=True)
    shutil.copyfile(loader, binary)
    res = tmp_path / "resources"
    res.mkdir()
    if runtime:
        lib = res / "python-runtime" / "lib"
        (lib / f"python{sys.version_info.major}.{sys.version_info.minor}").mkdir(parents=True)
        os.symlink(libpython(), lib / libpython().name)
    return binary, res


@linux_only
@pytest.mark.parametrize("runtime, reason", [(False, "cannot find the FMU's resources folder with its Python runtime"),
                                             (True, "standard library is missing")])
def test_loader_refuses_with_a_logged_reason_and_the_host_lives(tmp_path, loader, multi_host, runtime, reason):
    binary, res = _fake_fmu(tmp_path, loader, runtime)
    env = {"PATH": "/usr/bin:/bin", "PYTHONHOME": "/nonexistent"}  # never read by the loader
    r = subprocess.run([str(multi_host), "0.001", "1", "1", "1", str(binary), "guid", res.as_uri(), "0:0:0", "1"],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 4, (r.returncode, r.stderr)  # fmi2Instantiate returned NULL; no exit(1), no abort
    assert reason in r.stderr and "fmi2Instantiate returned NULL" in r.stderr, r.stderr


@linux_only
def test_loader_exports_every_fmi2_function_of_pythonfmus_wrapper(loader):
    import pythonfmu

    wrapper = next(Path(pythonfmu.__file__).parent.glob("resources/binaries/linux64/*.so"))

    def exported(p):
        out = subprocess.run(["nm", "-D", "--defined-only", str(p)], capture_output=True, text=True).stdout
        return {line.split()[-1] for line in out.splitlines() if line.split()[-1].startswith("fmi2")}

    if not shutil.which("nm"):
        pytest.skip("no nm")
    assert exported(loader) == exported(wrapper) and len(exported(loader)) > 30
    undefined = subprocess.run(["nm", "-D", "--undefined-only", str(loader)], capture_output=True, text=True).stdout
    assert "Py" not in undefined  # links no libpython: resolves it at run time


@linux_only
def test_fmi3_loader_exports_every_fmi3_function_of_pythonfmu3s_wrapper(tmp_path):
    from vga_fmu.fmi.standalone import StandaloneError, compile_loader

    if not shutil.which("nm"):
        pytest.skip("no nm")
    try:
        loader = compile_loader(tmp_path / "Model.so", fmi="3")
    except StandaloneError as e:
        pytest.skip(str(e))
    # the installed wheel's binary (not pythonfmu3.__file__: after an FMI 3.0 FMU ran in this process that
    # module may be the FMU's bundled copy, which carries no binaries)
    from importlib.metadata import distribution

    binaries = Path(distribution("pythonfmu3").locate_file("pythonfmu3/resources/binaries/x86_64-linux"))
    wrapper = next(binaries.glob("*.so"))

    def exported(p):
        out = subprocess.run(["nm", "-D", "--defined-only", str(p)], capture_output=True, text=True).stdout
        return {line.split()[-1] for line in out.splitlines() if line.split()[-1].startswith("fmi")}

    assert exported(loader) == exported(wrapper) and len(exported(loader)) > 70


def test_tracing_the_imports_leaves_no_extraction_behind(fmu_paths, tmp_path, monkeypatch):
    """The build runs the FMUs in a child to find the standard-library files they import; the child
    extracts each FMU into its temporary folder, which the build removes when the child has ended (it once
    left 2 MB per FMU and standalone build in /tmp, and filled the disk of a machine that built often)."""
    import tempfile

    from vga_fmu.fmi.standalone import traced_stdlib

    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr(tempfile, "tempdir", None)  # read TMPDIR again
    files = traced_stdlib([fmu_paths["VgaKinematics"]])
    assert "json/__init__.py" in files and "warnings.py" in files, files
    assert list(tmp_path.iterdir()) == []


def test_build_standalone_refuses_an_unknown_name_before_building(capsys):
    from vga_fmu.cli import main

    assert main(["build", "--standalone", "NoSuchFmu", "-o", "/nonexistent/out"]) == 2
    assert "NoSuchFmu" in capsys.readouterr().err


# ---------------------------------------------------------------- built FMUs (slow)

@pytest.fixture(scope="module")
def standalone(tmp_path_factory):
    """The standalone VgaActuator, FullCar and FullCarController, made from the session's fmus/."""
    from vga_fmu.fmi.standalone import StandaloneError, build_all

    out = tmp_path_factory.mktemp("standalone")
    try:
        paths = build_all(out, list(INPUTS), progress=lambda _m: None, ordinary_dir=ROOT / "fmus")
    except StandaloneError as e:
        pytest.skip(str(e))
    return dict(zip(INPUTS, paths))


def _spec(fmu: Path, folder: Path):
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    if not folder.exists():
        with zipfile.ZipFile(fmu) as z:
            z.extractall(folder)
    binary = folder / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    inputs = ",".join(f"{vr[n]}:{o!r}:{a!r}" for n, o, a in INPUTS[md.modelName])
    return [str(binary), md.guid, (folder / "resources").as_uri(), inputs, ",".join(str(vr[o]) for o in outs)]


def reference(fmu: Path, names=None) -> list[list[float]]:
    """The ordinary FMU stepped by fmpy with the inputs of INPUTS: per point, the outputs (``names``,
    default all in the model description's order) before the step."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [vr[n] for n in names] if names else [vr[v.name] for v in md.modelVariables if v.causality == "output"]
    ins = [(vr[n], o, a) for n, o, a in INPUTS[md.modelName]]
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="ref")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    rows = []
    for k in range(N):
        t = k * H
        sn = math.sin(2.0 * math.pi * FREQ * t)
        s.setReal([v for v, _, _ in ins], [o + a * sn for _, o, a in ins])
        rows.append(s.getReal(outs))
        s.doStep(t, H)
    s.terminate()
    s.freeInstance()
    return rows


def no_python(argv: list[str]) -> list[str]:
    from vga_fmu.fmi.standalone import no_python_command

    return no_python_command(argv)


@pytest.fixture(scope="module")
def namespace_ok():
    if os.geteuid() != 0 or not shutil.which("unshare"):
        pytest.skip("the no-Python host needs root and unshare (a mount namespace)")
    r = subprocess.run(no_python(["/bin/true"]), capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot make a mount namespace here: {r.stderr.strip()}")


def _run_c(multi_host, specs, cycles=2):
    argv = [str(multi_host), repr(H), str(N), repr(FREQ), str(cycles)] + [a for s in specs for a in s]
    return subprocess.run(no_python(argv), capture_output=True, text=True, timeout=600)


def _rows(stdout: str) -> dict:
    rows: dict = {}
    for line in stdout.splitlines():
        c, i, *vals = line.split()
        rows.setdefault((int(c), int(i)), []).append([float(v) for v in vals[1:]])
    return rows


def _assert_close(got, ref, what):
    assert len(got) == len(ref) == N, what
    worst = max(abs(a - b) / max(1.0, abs(b)) for g, r in zip(got, ref) for a, b in zip(g, r))
    assert worst <= 1e-12, f"{what}: largest relative difference {worst:g}"


@pytest.mark.e2e
@linux_only
def test_vga_actuator_and_full_car_side_by_side_in_a_c_host_with_no_python(standalone, multi_host, namespace_ok,
                                                                              tmp_path):
    specs = [_spec(standalone[n], tmp_path / n) for n in ("VgaActuator", "FullCar")]
    r = _run_c(multi_host, specs, cycles=2)  # instantiate, free, instantiate again
    assert r.returncode == 0, r.stderr[-3000:]
    rows = _rows(r.stdout)
    for i, name in enumerate(("VgaActuator", "FullCar")):
        ref = reference(ROOT / "fmus" / f"{name}.fmu")
        for cycle in (0, 1):
            _assert_close(rows[(cycle, i)], ref, f"{name} cycle {cycle}")


@pytest.mark.e2e
@linux_only
def test_four_actuators_full_car_and_controller_in_one_c_process_with_no_python(standalone, multi_host, namespace_ok,
                                                                                 tmp_path):
    names = ["VgaActuator"] * 4 + ["FullCar", "FullCarController"]
    specs = [_spec(standalone[n], tmp_path / n) for n in names]
    r = _run_c(multi_host, specs, cycles=2)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = _rows(r.stdout)
    refs = {n: reference(ROOT / "fmus" / f"{n}.fmu") for n in set(names)}
    for i, n in enumerate(names):
        for cycle in (0, 1):
            _assert_close(rows[(cycle, i)], refs[n], f"{n} #{i} cycle {cycle}")


@pytest.mark.e2e
@linux_only
def test_in_a_python_host_it_runs_in_that_interpreter(standalone):
    """fmpy in a fresh process: the same numbers as the ordinary build, and the FMU's own libpython is
    never loaded (no second interpreter)."""
    code = f"""
import sys, math
sys.path.insert(0, {str(HERE)!r})
from test_standalone import reference
ref = reference(__import__("pathlib").Path({str(ROOT / 'fmus' / 'VgaActuator.fmu')!r}))
got = reference(__import__("pathlib").Path({str(standalone['VgaActuator'])!r}))
maps = open("/proc/self/maps").read()
print(max(abs(a - b) for g, r in zip(got, ref) for a, b in zip(g, r)))
print(sum("python-runtime/lib/libpython" in line for line in maps.splitlines()))
print(sum("python-runtime/lib/pythonfmu-export.so" in line for line in maps.splitlines()) > 0)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    diff, own_libpython, wrapper = r.stdout.split()[-3:]
    assert float(diff) == 0.0
    assert own_libpython == "0"  # the host's interpreter ran it
    assert wrapper == "True"  # through the loader and pythonfmu's wrapper


@pytest.mark.e2e
@linux_only
def test_standalone_fmus_validate_check_weigh_and_build_reproducibly(standalone, tmp_path):
    from fmpy.validation import validate_fmu

    from vga_fmu.fmi.standalone import MAX_BYTES, build_all

    for name, p in standalone.items():
        assert validate_fmu(str(p)) == [], name
        assert p.stat().st_size <= MAX_BYTES, (name, p.stat().st_size)
        with zipfile.ZipFile(p) as z:
            names = z.namelist()
        assert not any(n.startswith("binaries/win64/") for n in names)
        assert f"resources/python-runtime/lib/libpython{sys.version_info.major}.{sys.version_info.minor}.so.1.0" in names
    r = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", str(standalone["VgaActuator"])],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    again = build_all(tmp_path / "again", ["VgaActuator"], progress=lambda _m: None, ordinary_dir=ROOT / "fmus")[0]
    assert again.read_bytes() == standalone["VgaActuator"].read_bytes()
    said = []  # the same inputs again: nothing to build
    before = standalone["VgaActuator"].stat().st_mtime_ns
    build_all(standalone["VgaActuator"].parent, ["VgaActuator"], progress=said.append, ordinary_dir=ROOT / "fmus")
    assert said == [f"up to date {standalone['VgaActuator']} (standalone, FMI 2.0)"]
    assert standalone["VgaActuator"].stat().st_mtime_ns == before


@pytest.mark.e2e
@linux_only
def test_host_env_check_of_a_standalone_fmu_needs_no_variable(standalone):
    from vga_fmu.hostenv import c_compiler, check_c_host, is_standalone

    if c_compiler() is None:
        pytest.skip("no C compiler")
    assert is_standalone(standalone["VgaActuator"]) and not is_standalone(ROOT / "fmus" / "VgaActuator.fmu")
    results = check_c_host({}, standalone["VgaActuator"], steps=30)  # PATH=/usr/bin:/bin and nothing else
    assert [r.status for r in results] == ["pass"] * 3, results


@pytest.mark.e2e
@linux_only
def test_a_folder_with_escaped_characters_in_its_uri_is_found(standalone, multi_host, namespace_ok, tmp_path):
    """pythonfmu 0.7's wrapper decodes only %20 and crashes on any other escape; the loader hands it the
    decoded path, so a standalone FMU extracted under such a folder runs."""
    folder = tmp_path / "Jos\u00e9 100% #1" / "VgaActuator"
    spec = _spec(standalone["VgaActuator"], folder)
    assert "%C3%A9" in spec[2] and "%25" in spec[2] and "%23" in spec[2]
    r = _run_c(multi_host, [spec], cycles=1)
    assert r.returncode == 0, r.stderr[-3000:]
    _assert_close(_rows(r.stdout)[(0, 0)], reference(ROOT / "fmus" / "VgaActuator.fmu"), "escaped folder")


@pytest.mark.e2e
@linux_only
def test_a_host_environment_with_a_wrong_pythonhome_and_a_preloaded_libpython(standalone, multi_host, tmp_path):
    """The loader reads no PYTHON* variable: with a libpython 3.11 preloaded (loaded, not started) and the
    PYTHONHOME of another version (which ends the process for an ordinary FMU) it starts its own runtime."""
    from vga_fmu.fmi.standalone import libpython

    others = [p for p in glob.glob("/root/.pyenv/versions/*") if not p.endswith(f"/{sys.version.split()[0]}")]
    wrong = others[0] if others else str(tmp_path)
    spec = _spec(standalone["VgaActuator"], tmp_path / "VgaActuator")
    argv = [str(multi_host), repr(H), str(N), repr(FREQ), "1", *spec]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=600,
                       env={"LD_PRELOAD": str(libpython()), "PYTHONHOME": wrong, "PYTHONPATH": wrong})
    assert r.returncode == 0, r.stderr[-3000:]
    _assert_close(_rows(r.stdout)[(0, 0)], reference(ROOT / "fmus" / "VgaActuator.fmu"), "preloaded libpython")
    other = _other_python()
    if other is not None:  # a libpython of another version loaded, not started: refused with a reason
        lib = other[1] / "lib" / f"libpython{other[0]}.so.1.0"
        r = subprocess.run(argv, capture_output=True, text=True, timeout=600, env={"LD_PRELOAD": str(lib)})
        assert r.returncode == 4, r.stderr[-3000:]
        assert f"libpython {other[0]}." in r.stderr and "loaded but not initialised" in r.stderr, r.stderr[-2000:]


def _other_python():
    """(version, prefix) of an installed CPython 3.10+ other than this one, with headers and a shared libpython."""
    for lib in sorted(glob.glob("/root/.pyenv/versions/3.1[0-9]*/lib/libpython3.*.so.1.0")):
        prefix = Path(lib).parent.parent
        ver = Path(lib).name[len("libpython"):-len(".so.1.0")]
        if ver != f"{sys.version_info.major}.{sys.version_info.minor}" and (prefix / "include" / f"python{ver}").is_dir():
            return ver, prefix
    return None


@pytest.mark.e2e
@linux_only
def test_a_c_host_that_embeds_another_python_runs_the_fmus_in_it(standalone, tmp_path):
    found, cc = _other_python(), c_compiler()
    if found is None or cc is None:
        pytest.skip("needs a C compiler and another CPython 3.10+ with headers and a shared libpython")
    ver, prefix = found
    exe = tmp_path / "embed_host"
    b = subprocess.run([cc, "-O1", "-DEMBED_PYTHON", f"-I{prefix}/include/python{ver}", "-o", str(exe),
                        str(MULTI_HOST_C), f"-L{prefix}/lib", f"-lpython{ver}", f"-Wl,-rpath,{prefix}/lib", "-ldl",
                        "-lm"], capture_output=True, text=True)
    assert b.returncode == 0, b.stderr
    specs = [_spec(standalone[n], tmp_path / n) for n in ("VgaActuator", "FullCar")]
    argv = [str(exe), repr(H), str(N), repr(FREQ), "2", *[a for s in specs for a in s]]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=600, env={"PYTHONHOME": str(prefix)})
    assert r.returncode == 0, r.stderr[-3000:]
    assert f"embedded Python {ver}." in r.stderr
    # the FMU runs compiled code under that interpreter exactly when it carries modules built for it
    # (.ci/run prepares every installed Python; a build without them falls back to the same Python sources)
    tag = f".cpython-{ver.replace('.', '')}-"
    for n in ("VgaActuator", "FullCar"):
        with zipfile.ZipFile(standalone[n]) as z:
            carries = any(tag in m for m in z.namelist())
        want = f"per-step code: compiled (Cython, {tag[:-1]}" if carries else "per-step code: pure"
        assert want in r.stderr, (n, want, r.stderr[-2000:])
    rows = _rows(r.stdout)
    for i, n in enumerate(("VgaActuator", "FullCar")):
        ref = reference(ROOT / "fmus" / f"{n}.fmu")
        for cycle in (0, 1):
            _assert_close(rows[(cycle, i)], ref, f"{n} under Python {ver}, cycle {cycle}")


# ---------------------------------------------------------------- FMI 3.0

FMI3_HOST_C = HERE / "c_host" / "fmi3_host.c"


@pytest.fixture(scope="module")
def standalone3(tmp_path_factory):
    from vga_fmu.fmi.standalone import StandaloneError, build_all

    out = tmp_path_factory.mktemp("standalone3")
    try:
        paths = build_all(out, ["VgaActuator", "FullCar"], progress=lambda _m: None,
                          ordinary_dir=ROOT / "fmus" / "fmi3", fmi="3")
    except StandaloneError as e:
        pytest.skip(str(e))
    return dict(zip(["VgaActuator", "FullCar"], paths))


def _spec3(fmu: Path, folder: Path):
    """fmi3_host arguments of ``fmu`` extracted to ``folder``, and the output names in their order."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    binary = folder / "binaries" / "x86_64-linux" / f"{md.coSimulation.modelIdentifier}.so"
    inputs = ",".join(f"{vr[n]}:{o!r}:{a!r}" for n, o, a in INPUTS[md.modelName])
    return [str(binary), md.instantiationToken, str(folder / "resources") + "/", inputs,
            ",".join(str(vr[o]) for o in outs)], outs


@pytest.mark.e2e
@linux_only
def test_fmi3_standalone_fmus_side_by_side_in_a_c_host_with_no_python(standalone3, namespace_ok, tmp_path):
    from fmpy.validation import validate_fmu

    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler")
    exe = tmp_path / "fmi3_host"
    b = subprocess.run([cc, "-O1", "-Wall", "-o", str(exe), str(FMI3_HOST_C), "-ldl", "-lm"], capture_output=True,
                       text=True)
    assert b.returncode == 0, b.stderr
    names = ["VgaActuator", "FullCar"]
    specs = [_spec3(standalone3[n], tmp_path / n) for n in names]
    argv = [str(exe), repr(H), str(N), repr(FREQ), "2"] + [a for s, _ in specs for a in s]
    r = subprocess.run(no_python(argv), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = _rows(r.stdout)
    for i, n in enumerate(names):
        ref = reference(ROOT / "fmus" / f"{n}.fmu", specs[i][1])  # the FMI 2.0 ordinary build
        for cycle in (0, 1):
            _assert_close(rows[(cycle, i)], ref, f"FMI 3.0 {n} cycle {cycle}")
        assert validate_fmu(str(standalone3[n])) == []
        with zipfile.ZipFile(standalone3[n]) as z:
            assert not any(m.startswith("binaries/x86_64-windows/") for m in z.namelist())
        from vga_fmu.fmi.standalone import MAX_BYTES

        assert standalone3[n].stat().st_size <= MAX_BYTES
    # in fmpy (a Python host) it runs in that interpreter: the same outputs as the ordinary FMI 3.0 build
    code = f"""
from fmpy import simulate_fmu
a = simulate_fmu({str(standalone3['VgaActuator'])!r}, stop_time=0.2, output_interval=1e-3, output=["F_act", "E_elec"])
b = simulate_fmu({str(ROOT / 'fmus' / 'fmi3' / 'VgaActuator.fmu')!r}, stop_time=0.2, output_interval=1e-3,
                 output=["F_act", "E_elec"])
print(max(abs(a[k] - b[k]).max() for k in ("F_act", "E_elec")), "python-runtime/lib/libpython" in open("/proc/self/maps").read())
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split()[-2:] == ["0.0", "False"], r.stdout


def _fmusim():
    return os.environ.get("FMUSIM") or shutil.which("fmusim")


@pytest.mark.e2e
@linux_only
def test_fmusim_runs_the_standalone_fmus_with_no_python_and_no_warning(standalone, standalone3, namespace_ok,
                                                                       tmp_path):
    """The Reference-FMUs' C fmusim (FMI 2.0 and 3.0; $FMUSIM or on PATH, built as
    docs/vehicle-integration.md says) in the no-Python namespace, logging on at level warning."""
    fmusim = _fmusim()
    if fmusim is None:
        pytest.skip("no fmusim ($FMUSIM or on PATH)")
    inputs = tmp_path / "in.csv"
    rows = ["time,F_ref,alpha"] + [f"{k * H!r},{350 * 9.81 + 200.0 * math.sin(2 * math.pi * FREQ * k * H)!r},0"
                                   for k in range(N + 1)]
    inputs.write_text("\n".join(rows) + "\n")
    ref = reference(ROOT / "fmus" / "VgaActuator.fmu", ["F_act", "E_elec"])
    for label, fmu in (("FMI 2.0", standalone["VgaActuator"]), ("FMI 3.0", standalone3["VgaActuator"])):
        out = tmp_path / f"out_{label[4]}.csv"
        argv = [fmusim, "--interface-type", "cs", "--stop-time", repr(N * H), "--output-interval", repr(H),
                "--input-file", str(inputs), "--output-file", str(out), "--output-variable", "F_act",
                "--output-variable", "E_elec", "--log-level", "warning", "--logging-on", str(fmu)]
        r = subprocess.run(no_python(argv), capture_output=True, text=True, timeout=600, cwd=tmp_path)
        assert r.returncode == 0 and r.stdout.strip() == "" and r.stderr.strip() == "", (label, r.stdout, r.stderr)
        got = [[float(x) for x in line.split(",")[1:]] for line in out.read_text().splitlines()[1:]]
        _assert_close(got[:N], ref, f"fmusim {label}")


@pytest.mark.e2e
@linux_only
def test_no_invalid_memory_access_up_to_the_exit_of_a_c_host(standalone, multi_host, tmp_path):
    """valgrind over a C process with VgaActuator and FullCar (instantiate, free, instantiate again, exit):
    pythonfmu 0.7's exit-time use after free (finalizePythonInterpreter in _dl_fini) does not happen."""
    if not shutil.which("valgrind"):
        pytest.skip("no valgrind")
    specs = [_spec(standalone[n], tmp_path / n) for n in ("VgaActuator", "FullCar")]
    argv = ["valgrind", "--error-exitcode=9", str(multi_host), repr(H), "20", repr(FREQ), "2",
            *[a for s in specs for a in s]]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=900, env={"PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr[-3000:]
    assert "ERROR SUMMARY: 0 errors" in r.stderr
