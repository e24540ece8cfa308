"""An FMU whose ``do_step`` raises (fmi2Fatal from pythonfmu): the checker survives and names the cause.

pythonfmu 0.7 releases the Python objects of an instance whose ``do_step`` raised once when it
reports the exception and again in fmi2FreeInstance, and the process dies at a later
instantiation (``tools/upstream/pythonfmu_fatal/repro.py``). The FMI standard allows no call to an
FMU after fmi2Fatal anyway: the check host makes none (not even fmi2FreeInstance), refuses to
instantiate it again in that process, and ``vga-fmu check`` runs the checks still to come in a
fresh process. The FMU here is a trivial one built with ``pythonfmu build`` (no project code),
checked in fresh processes.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
REPRO = ROOT / "tools" / "upstream" / "pythonfmu_fatal" / "repro.py"

pytestmark = [pytest.mark.fmu,
              pytest.mark.skipif(not sys.platform.startswith("linux"), reason="measured on Linux only")]


@pytest.fixture(scope="module")
def raiser(tmp_path_factory) -> Path:
    sys.path.insert(0, str(REPRO.parent))
    try:
        import repro
    finally:
        sys.path.remove(str(REPRO.parent))
    return Path(repro.build(str(tmp_path_factory.mktemp("raiser"))))


def _fresh(code: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_the_defect_freeing_an_instance_whose_do_step_raised_kills_the_process(raiser, tmp_path):
    # the reason for what the host does: if pythonfmu is fixed, this fails and the restart can go
    p = subprocess.run([sys.executable, str(REPRO), "--fmu", str(raiser), "--free"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    # an instance holds two references to the FMU class (pythonfmu's pClass_, and the instance's to its
    # type): freeing the one that raised gives back three, so the class is freed while in use
    out = p.stdout.splitlines()
    made = int(out[0].rsplit(" ", 1)[1])
    assert out[0].startswith("instance 0: class references") and "fatal" in out[1], p.stdout + p.stderr
    assert out[2] == f"instance 0: freed; class references {made - 3}", p.stdout + p.stderr
    # without fmi2FreeInstance after the fatal the class keeps its references and the process runs on
    q = subprocess.run([sys.executable, str(REPRO), "--fmu", str(raiser)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert q.returncode == 0 and "all instances ran" in q.stdout, q.stdout + q.stderr
    before = [int(line.rsplit(" ", 1)[1]) for line in q.stdout.splitlines() if line.endswith(tuple("0123456789"))
              and ": class references" in line]
    assert before and before == sorted(before), q.stdout


def test_the_host_makes_no_call_after_fmi2fatal_and_survives(raiser, tmp_path):
    code = f"""
from vga_fmu.contract.host import FmuFile, Instance, run
fmu = FmuFile({str(raiser)!r})
for k in range(3):
    try:
        inst = Instance(fmu)
    except Exception as e:
        print("refused:", type(e).__name__, e)
        continue
    times, rows, problem = run(inst, [], ["y"], lambda t: [], 20, 0.01)
    inst.free()
    print("problem:", problem)
    print("fatal:", getattr(fmu, "fatal", None))
fmu.close()
print("survived")
from vga_fmu import fatal  # the heap pythonfmu damaged at the fatal is not finalized (vga_fmu.fatal)
assert fatal.SEEN, "the fatal was not recorded"
fatal.end_process(0)
"""
    p = _fresh(code, tmp_path)
    assert p.returncode == 0, f"{p.returncode}\n{p.stdout}{p.stderr}"
    lines = p.stdout.splitlines()
    assert lines[0].startswith("problem: fmi2DoStep at t = 0.05 s returned fmi2Fatal: ") and \
        "RuntimeError('do_step raises')" in lines[0], p.stdout
    assert lines[1].startswith("fatal: fmi2DoStep at t = 0.05 s returned fmi2Fatal (") and "do_step raises" in lines[1]
    assert [x for x in lines if x.startswith("refused: FatalEarlier not instantiated: fmi2DoStep")] == lines[2:4], \
        p.stdout
    assert lines[-1] == "survived"


MASTER_TWICE = """
import sys
from vga_fmu.cosim import CosimError, run_scenario
doc = {"name": "raiser", "components": {"r": {"fmu": sys.argv[1]}}, "connections": [],
       "simulation": {"step": 0.01, "stop_time": 0.1}, "record": {"interval": 0.01, "variables": ["r.y"]}}
for k in range(3):
    try:
        run_scenario(doc, backend="fmu", plots=False)
    except CosimError as e:
        print(f"run {k}: stopped: {e}", flush=True)
print("the master survived", flush=True)
from vga_fmu import fatal
assert len(fatal.SEEN) == 3, fatal.SEEN
fatal.end_process(0)
"""


def test_the_master_makes_no_call_after_fmi2fatal_and_survives_runs_again(raiser, tmp_path):
    """The master stops a run whose FMU returned fmi2Fatal and then calls nothing of that instance
    (no fmi2Terminate, no fmi2FreeInstance): three runs of the raising FMU in one process all stop
    with the fatal status named, and the process lives on (freeing it would crash it, above)."""
    p = subprocess.run([sys.executable, "-c", MASTER_TWICE, str(raiser)], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr[-2000:]
    runs = [ln for ln in p.stdout.splitlines() if ln.startswith("run ")]
    assert [ln.split(":", 1)[0] for ln in runs] == ["run 0", "run 1", "run 2"], p.stdout
    assert all("at t = 0.05 s: fmi2DoStep failed with status 4 (fatal)" in ln for ln in runs), p.stdout
    assert p.stdout.splitlines()[-1] == "the master survived"


def test_vga_fmu_run_of_a_fatal_fmu_exits_1_not_by_a_signal(raiser, tmp_path):
    """The command line reports the fatal and exits 1, in a process whose heap pythonfmu damaged
    (vga_fmu.fatal.end_process), with and without a virtual environment's variables."""
    import os

    import yaml

    s = tmp_path / "raiser.yaml"
    s.write_text(yaml.safe_dump({"name": "raiser", "components": {"r": {"fmu": str(raiser)}}, "connections": [],
                                 "simulation": {"step": 0.01, "stop_time": 0.1},
                                 "record": {"interval": 0.01, "variables": ["r.y"]}}))
    venv = str(Path(sys.executable).parent.parent)
    for env in (dict(os.environ), dict(os.environ, VIRTUAL_ENV=venv, VIRTUAL_ENV_PROMPT="(.venv) ",
                                        PATH=f"{Path(sys.executable).parent}:{os.environ.get('PATH', '')}")):
        for _ in range(3):
            p = subprocess.run([sys.executable, "-m", "vga_fmu", "run", str(s), "--out", str(tmp_path / "o"), "-q"],
                               cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)
            assert p.returncode == 1, (p.returncode, p.stderr[-2000:])
            assert "fmi2DoStep failed with status 4 (fatal)" in p.stderr and "no results written" in p.stderr
