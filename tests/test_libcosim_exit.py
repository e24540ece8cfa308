"""pythonfmu 0.7's use after free at process exit (issue 8, item 6) and the exit guard.

Every process that instantiated a pythonfmu 0.7 FMU releases a freed
``shared_ptr`` control block a second time at exit (pythonfmu's
``finalizePythonInterpreter`` after the static destructor of ``pyState``); now and
then that corrupts malloc and the process aborts after its work is done
("corrupted double-linked list", exit 134). The abort is rare and depends on the
heap, the stale release is not: valgrind reports an invalid read in every such
process. The test looks at its cause under gdb (valgrind is too slow for the
suite; ``repro.py --valgrind K`` does that), in fresh processes run by
``tools/upstream/libcosim_exit/repro.py`` (libcosimpy, an OspSystemStructure of
VgaActuator, QuarterCar and Skyhook, a time-series observer): without the guard
the exit-time ``finalizePythonInterpreter`` finds the freed block still in
``pyState`` (the check can fail), with ``vga_fmu.fmi.exit_guard.install()`` in the
host, or as every project FMU does when it is instantiated, it finds ``pyState``
empty and every process exits with 0. docs/vehicle-integration.md, "libcosim: abort at exit".
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
REPRO = ROOT / "tools" / "upstream" / "libcosim_exit" / "repro.py"

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the defect and the guard are Linux-only")


@pytest.fixture(scope="module")
def fmu_dir(fmu_paths):
    return Path(fmu_paths["VgaActuator"]).parent


def _repro(tmp_path, fmu_dir, *args):
    pytest.importorskip("libcosimpy")
    out = subprocess.run([sys.executable, str(REPRO), "--fmus", "project", "--fmu-dir", str(fmu_dir), *args],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1]), out.stdout


@linux
@pytest.mark.skipif(shutil.which("gdb") is None or shutil.which("nm") is None, reason="needs gdb and nm")
@pytest.mark.e2e  # many fresh processes: 12 s
def test_libcosim_processes_exit_clean_with_the_exit_guard(tmp_path, fmu_dir):
    # the defect: without the guard, the exit-time finalizePythonInterpreter finds pyState still
    # holding the control block its static destructor has already freed (the check can fail)
    bare, log = _repro(tmp_path, fmu_dir, "--guard", "none", "--runs", "0", "--gdb", "1")
    assert bare["complete"] == 1 and bare["gdb_exit_finalize_calls"] >= 1, log
    assert bare["gdb_stale_releases"] == bare["gdb_exit_finalize_calls"], (
        "pythonfmu's exit-time use after free was not seen: if a newer pythonfmu fixed it, "
        "vga_fmu.fmi.exit_guard and this test can go\n" + log)
    # with the guard in the host: it finds the three pythonfmu binaries, every process writes its
    # results and exits with 0, and at exit pyState is empty: nothing freed is touched
    guarded, log = _repro(tmp_path, fmu_dir, "--guard", "host", "--runs", "4", "--gdb", "2")
    assert guarded["exit_codes"] == {"0": 4, "gdb:0": 2}, log
    assert guarded["complete"] == 6 and guarded["guarded_binaries"] == [3], log
    assert guarded["gdb_exit_finalize_calls"] >= 2 and guarded["gdb_stale_releases"] == 0, log
    # the FMUs as shipped guard themselves: a host that does nothing is covered
    own, log = _repro(tmp_path, fmu_dir, "--guard", "fmu", "--runs", "2", "--gdb", "1")
    assert own["exit_codes"] == {"0": 2, "gdb:0": 1} and own["complete"] == 3, log
    assert own["gdb_exit_finalize_calls"] >= 1 and own["gdb_stale_releases"] == 0, log


@linux
def test_exit_guard_releases_only_pythonfmu_binaries_and_fmus_still_instantiate(tmp_path, fmu_dir):
    """In a fresh fmpy process: the guard finds the binary (its folder deleted by simulate_fmu),
    releasing it leaves later instances working, and a process with no FMU has nothing to release."""
    code = (
        "import sys\n"
        "from fmpy import simulate_fmu\n"
        "import importlib.util\n"
        "spec = importlib.util.spec_from_file_location('vga_exit_guard', sys.argv[3])\n"
        "exit_guard = importlib.util.module_from_spec(spec)\n"
        "spec.loader.exec_module(exit_guard)  # from its file: this host imports no vga_fmu\n"
        "assert exit_guard.applies()\n"
        "assert exit_guard.pythonfmu_binaries() == [] and exit_guard.release() == []\n"
        "r = simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=1e-3)\n"
        "found = exit_guard.pythonfmu_binaries()\n"
        "assert len(found) == 1 and found[0].endswith('/binaries/linux64/Skyhook.so'), found\n"
        "assert exit_guard.release() == found\n"
        "r = simulate_fmu(sys.argv[2], stop_time=0.01, output_interval=1e-3)  # a new instance after release\n"
        "assert abs(r['F_act'][-1] - 3433.5) < 1.0, r['F_act'][-1]\n"
        "assert exit_guard.install() and exit_guard.install()  # once per process\n"
        "print('ok', len(exit_guard.pythonfmu_binaries()))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([sys.executable, "-c", code, str(fmu_dir / "Skyhook.fmu"), str(fmu_dir / "VgaActuator.fmu"),
                          str(ROOT / "src" / "vga_fmu" / "fmi" / "exit_guard.py")], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120)
    assert out.returncode == 0 and out.stdout.split()[-2:] == ["ok", "1"], out.stdout[-2000:] + out.stderr[-2000:]
