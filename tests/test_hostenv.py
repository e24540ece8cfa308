"""vga-fmu host-env: what each kind of host needs, printed and checked.

The printed launcher line is taken as a user takes it (the tool's command put in for ``TOOL``:
here the C host, tests/c_host/host.c), and ``--check`` loads VgaActuator.fmu through that C host
with only its variables; without them the same host fails to load it (the line is what makes it
work). Nothing is printed to be exported.
"""

import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from vga_fmu.hostenv import (c_compiler, check_c_host, environment_warnings, host_environment, interpreter_facts,
                             launcher_line, report)

ROOT = Path(__file__).resolve().parent.parent


def _needs_c_host():
    if not sys.platform.startswith("linux"):
        pytest.skip("the C host uses dlopen and the linux64 binary")
    if c_compiler() is None:
        pytest.skip("no C compiler (cc, gcc, clang or $CC) on PATH")
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        pytest.skip("this interpreter is a static build: no libpython to preload")


def test_facts_and_lines_of_this_interpreter():
    _needs_c_host()
    f = interpreter_facts()
    assert Path(f["executable"]).resolve() == Path(sys.executable).resolve()
    assert f["venv"] == (sys.prefix != sys.base_prefix) and f["base_prefix"] == sys.base_prefix
    assert Path(f["libpython"]).is_file() and ".so" in Path(f["libpython"]).name
    env = host_environment(f)
    assert env["LD_PRELOAD"] == f["libpython"] and env["PYTHONHOME"] == sys.base_prefix
    assert ("PYTHONPATH" in env) == f["venv"]
    lines = report(f, environ={})
    assert [ln for ln in lines if not ln.startswith("#")] == [launcher_line(env)]
    assert not any(ln.startswith("export ") for ln in lines)  # set in the tool's launcher only
    assert any("pythonfmu in this interpreter" in ln for ln in lines)
    assert any(ln.startswith("# standalone FMUs") and "needs nothing" in ln for ln in lines)
    assert any("embeds its own Python" in ln and "nothing" in ln for ln in lines)
    assert not any("WARNING" in ln for ln in lines)


def test_environment_warnings_name_a_wrong_pythonhome_and_an_exported_preload(tmp_path):
    f = {"version": "%d.%d.%d" % sys.version_info[:3]}
    assert environment_warnings(f, {}) == []
    assert environment_warnings(f, {"PYTHONHOME": sys.base_prefix}) == []  # this version's stdlib is there
    (w,) = environment_warnings(f, {"PYTHONHOME": str(tmp_path)})
    assert str(tmp_path) in w and "exit 1" in w and "standalone FMUs ignore it" in w
    (w,) = environment_warnings(f, {"LD_PRELOAD": "/x/libpython3.11.so.1.0"})
    assert "launcher only" in w
    assert environment_warnings(f, {"LD_PRELOAD": "/x/libfoo.so"}) == []


def test_the_printed_lines_load_an_fmu_through_the_c_host(fmu_paths, tmp_path):
    """Paste the lines into sh, start the C host from there: it loads and steps VgaActuator;
    the same host in the same clean environment without the lines does not."""
    _needs_c_host()
    exe = tmp_path / "host"
    subprocess.run([c_compiler(), "-O1", "-o", str(exe), str(ROOT / "tests" / "c_host" / "host.c"), "-ldl", "-lm"],
                   check=True, capture_output=True)
    fmu = fmu_paths["VgaActuator"]
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path / "fmu")
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    args = [str(exe), str(tmp_path / "fmu" / "binaries" / "linux64" / "VgaActuator.so"), md.guid,
            (tmp_path / "fmu" / "resources").as_uri(), str(vr["F_ref"]), str(vr["alpha"]), str(vr["F_act"]),
            str(vr["E_elec"]), "0.001", "5", "3433.5", "200", "10"]
    out = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "host-env"], capture_output=True, text=True,
                         cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    (line,) = [ln for ln in out.stdout.splitlines() if ln.startswith("env ")]
    assert line.endswith(" TOOL") and "LD_PRELOAD=" in line and "PYTHONHOME=" in line
    script = "exec " + line[: -len("TOOL")] + '"$@"'
    clean = {"PATH": "/usr/bin:/bin"}
    with_lines = subprocess.run(["sh", "-c", script, "sh", *args], capture_output=True, text=True, env=clean,
                                timeout=120)
    assert with_lines.returncode == 0, with_lines.stderr
    assert len(with_lines.stdout.splitlines()) == 5
    without = subprocess.run(args, capture_output=True, text=True, env=clean, timeout=120)
    assert without.returncode != 0 and "undefined symbol" in without.stderr


def test_check_loads_vga_actuator_like_the_library(fmu_paths):
    _needs_c_host()
    results = check_c_host(host_environment(interpreter_facts()), fmu_paths["VgaActuator"], steps=30)
    assert [r.name for r in results] == ["host_env.compile", "host_env.load", "host_env.F_act"]
    assert all(r.status == "pass" for r in results), results
    assert float(results[-1].value) <= 1e-9


def test_the_fmus_need_nothing_from_the_interpreters_site_packages(fmu_paths):
    """What the report says: pythonfmu's Python part and vga_fmu come with the FMU, so the check
    passes with LD_PRELOAD and PYTHONHOME only."""
    _needs_c_host()
    env = host_environment(interpreter_facts())
    env.pop("PYTHONPATH", None)
    results = check_c_host(env, fmu_paths["VgaActuator"], steps=10)
    assert all(r.status == "pass" for r in results), results


def test_check_fails_with_a_wrong_environment(fmu_paths):
    _needs_c_host()
    env = host_environment(interpreter_facts())
    env["PYTHONHOME"] = "/nonexistent"
    results = check_c_host(env, fmu_paths["VgaActuator"], steps=3)
    assert results[-1].name == "host_env.load" and results[-1].status == "fail"


def test_cli_host_env_check(fmu_paths, capsys):
    _needs_c_host()
    from vga_fmu.cli import main

    fmu = fmu_paths["VgaActuator"]
    assert main(["host-env", "--check", "--fmu", str(fmu)]) == 0
    text = capsys.readouterr().out
    assert "env LD_PRELOAD=" in text and "PASS" in text and "3 passed" in text


def test_an_interpreter_that_cannot_answer(tmp_path, capsys):
    from vga_fmu.cli import main

    assert main(["host-env", "--python", str(tmp_path / "no-python")]) == 2
    assert "host-env:" in capsys.readouterr().err


def test_pythonhome_is_needed_only_when_another_python3_comes_first_on_path(fmu_paths, tmp_path):
    """The docs' claim: without PYTHONHOME the embedded interpreter takes the standard library of the
    first python3 on PATH, else its build prefix. A libpython outside /usr works without it when no
    python3 is on PATH; with the system's python3 first on PATH fmi2Instantiate returns NULL."""
    _needs_c_host()
    import shutil as _sh

    f = interpreter_facts()
    system = _sh.which("python3", path="/usr/bin")
    if f["base_prefix"].startswith("/usr") or system is None:
        pytest.skip("needs a libpython outside /usr and a system python3 in /usr/bin")
    exe = tmp_path / "host"
    subprocess.run([c_compiler(), "-O1", "-o", str(exe), str(ROOT / "tests" / "c_host" / "host.c"), "-ldl", "-lm"],
                   check=True, capture_output=True)
    fmu = fmu_paths["VgaActuator"]
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path / "fmu")
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    args = [str(exe), str(tmp_path / "fmu" / "binaries" / "linux64" / "VgaActuator.so"), md.guid,
            (tmp_path / "fmu" / "resources").as_uri(), str(vr["F_ref"]), str(vr["alpha"]), str(vr["F_act"]),
            str(vr["E_elec"]), "0.001", "3", "3433.5", "200", "10"]
    alone = subprocess.run(args, capture_output=True, text=True, env={"LD_PRELOAD": f["libpython"]}, timeout=120)
    assert alone.returncode == 0, alone.stderr
    behind = subprocess.run(args, capture_output=True, text=True, timeout=120,
                            env={"LD_PRELOAD": f["libpython"], "PATH": "/usr/bin:/bin"})
    assert behind.returncode == 4 and "fmi2Instantiate returned NULL" in behind.stderr, behind.stderr[-2000:]
    home = subprocess.run(args, capture_output=True, text=True, timeout=120,
                          env={"LD_PRELOAD": f["libpython"], "PATH": "/usr/bin:/bin", "PYTHONHOME": f["base_prefix"]})
    assert home.returncode == 0, home.stderr
