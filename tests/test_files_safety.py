"""Issue 9, items 9-15: nothing of the user's is lost, outputs checked first, leftovers of killed runs
cleaned, sweep workers end with their parent, file modes follow the umask, the point allow-list."""

import json
import os
import signal
import socket
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from vga_fmu import sweep as S
from vga_fmu.cli import main
from vga_fmu.cosim import ScenarioError, load_scenario, run_scenario
from vga_fmu.cosim import backends, outdir
from vga_fmu.cosim import run as run_mod

ROOT = Path(__file__).resolve().parent.parent
FIG11 = ROOT / "scenarios" / "fig11_force_tracking.yaml"
SHORT = {"simulation.stop_time": 0.02}

BASE = {
    "name": "t",
    "wiring": "actuator",
    "inputs": {"kinematics.alpha": 0.0, "force.F_ref": 3433.5},
    "simulation": {"stop_time": 0.01, "step": 1.0e-4},
    "record": {"variables": ["force.F_ref", "kinematics.F_act"]},
}


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _scenario(tmp_path, **changes) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump({**BASE, **changes}, sort_keys=False))
    return p


# --- item 9: --out replaces only what this tool wrote

@pytest.mark.parametrize("user", ["holiday.png", "photos.png/beach.png", "results.csv/x", "notes.txt"])
def test_out_folder_with_user_files_is_refused_and_kept(tmp_path, user):
    out = tmp_path / "res"
    (out / user).parent.mkdir(parents=True, exist_ok=True)
    (out / user).write_text("mine")
    with pytest.raises(outdir.OutputError, match="holds files this tool did not write"):
        run_scenario(_scenario(tmp_path), backend="direct", out_dir=out)
    assert (out / user).read_text() == "mine"


def test_a_result_folder_of_ours_is_replaced_but_not_with_a_file_added(tmp_path):
    out = tmp_path / "res"
    first = run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    manifest = json.loads((out / outdir.MANIFEST).read_text())
    assert manifest["written_by"] == "vga-fmu run"
    assert sorted(manifest["files"]) == ["report.html", "results.csv", "summary.json"]
    run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)  # ours: replaced
    (out / "holiday.png").write_text("mine")
    with pytest.raises(outdir.OutputError, match=r"holiday\.png"):
        run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    assert (out / "holiday.png").read_text() == "mine"
    assert first.files


def test_a_result_folder_from_before_manifests_is_still_ours(tmp_path):
    out = tmp_path / "res"
    run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    (out / outdir.MANIFEST).unlink()  # as written by an older version: summary.json lists the files
    run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    assert (out / "results.csv").is_file()


@pytest.mark.parametrize("name", [".", "..", "../escape", "/tmp/escape", ".hidden", "a/b"])
def test_scenario_names_must_be_plain_folder_names(tmp_path, name):
    with pytest.raises(ScenarioError) as e:
        load_scenario(_scenario(tmp_path, name=name))
    assert e.value.problems[0].startswith(f"{tmp_path / 's.yaml'}: name: must be a plain folder name")


def test_name_dot_does_not_replace_the_results_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "other_run.txt").write_text("keep")
    _scenario(tmp_path, name=".")
    assert main(["run", "s.yaml", "--backend", "direct", "-q"]) == 2
    assert (tmp_path / "results" / "other_run.txt").read_text() == "keep"
    assert "s.yaml: name: must be a plain folder name" in capsys.readouterr().err


# --- item 10: sweep names and sweep folders

@pytest.mark.parametrize("name", ["../../../escaped", "/tmp/escaped", "..", "a/b"])
def test_sweep_names_must_be_plain_folder_names(tmp_path, name):
    with pytest.raises(S.SweepError, match="name: must be a plain folder name"):
        S.from_dict({"name": name, "point": "vga_fmu.sweep:kinematics_point", "grid": {"gamma_deg": [0.0]}})


def test_sweep_folder_with_user_files_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "sweep.csv").write_text("my own table")
    sw = S.from_dict({"point": "vga_fmu.sweep:kinematics_point", "grid": {"gamma_deg": [0.0]}})
    with pytest.raises(S.OutputError):
        S.run(sw, out, workers=1, progress=False)
    assert (out / "sweep.csv").read_text() == "my own table"
    spec = tmp_path / "k.yaml"
    spec.write_text(yaml.safe_dump({"point": "vga_fmu.sweep:kinematics_point", "grid": {"gamma_deg": [0.0]}}))
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "1"]) == 2
    assert f"{spec}: --out: output folder {out} holds files this tool did not write" in capsys.readouterr().err
    res = S.run(sw, tmp_path / "fresh", workers=1, progress=False)  # a fresh folder is marked and reusable
    assert (tmp_path / "fresh" / S.MARKER).is_file()
    assert S.run(sw, tmp_path / "fresh", workers=1, progress=False).cached == len(res.rows)


# --- item 11: an unwritable output is found before anything runs

def test_unwritable_out_is_refused_before_running(tmp_path, monkeypatch, capsys):
    def never(*a, **k):
        raise AssertionError("a component was made although the output cannot be written")

    monkeypatch.setattr(run_mod, "make_component", never)
    with pytest.raises(outdir.OutputError, match="cannot write the output folder /proc/vga-fmu-x"):
        run_scenario(_scenario(tmp_path), backend="direct", out_dir="/proc/vga-fmu-x")
    assert main(["run", str(_scenario(tmp_path)), "--backend", "direct", "--out", "/proc/vga-fmu-x", "-q"]) == 2
    assert "s.yaml: --out: cannot write the output folder /proc/vga-fmu-x" in capsys.readouterr().err


# --- item 12: SIGTERM like Ctrl-C; leftovers of killed runs cleaned by the next run

def _start_run(tmp_path, fmu_paths, out):
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir(exist_ok=True)
    env = dict(os.environ, TMPDIR=str(tmpdir))
    cmd = [sys.executable, "-m", "vga_fmu.cli", "run", str(FIG11), "--out", str(out), "-q",
           "--fmu-dir", str(Path(fmu_paths["VgaDrive"]).parent), "--set", "simulation.stop_time=20"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    for _ in range(600):  # until the five FMUs are extracted (the run has started)
        if len(list(tmpdir.glob("vga-fmu-fmu-*"))) >= 5 or proc.poll() is not None:
            break
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, proc.communicate()
    return proc, tmpdir


@pytest.mark.parametrize("sig, code, text", [(signal.SIGTERM, 143, "terminated (SIGTERM)"),
                                             (signal.SIGINT, 130, "interrupted")])
def test_sigterm_of_run_frees_every_fmu_and_leaves_nothing(tmp_path, fmu_paths, sig, code, text):
    """Also while an FMU's Python runs in doStep: the stop waits for the step, not a fatal FMU status."""
    out = tmp_path / "res"
    proc, tmpdir = _start_run(tmp_path, fmu_paths, out)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert f"{text}; every FMU freed, no results written" in err and "Traceback" not in err
    assert list(tmpdir.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tmpdir"]


def test_leftovers_of_a_killed_run_are_cleaned_by_the_next_run(tmp_path, fmu_paths, monkeypatch):
    out = tmp_path / "res"
    proc, tmpdir = _start_run(tmp_path, fmu_paths, out)
    proc.kill()
    proc.wait(timeout=30)
    left = list(tmpdir.glob("vga-fmu-fmu-*"))
    assert len(left) == 5  # SIGKILL: nothing could clean up
    foreign = tmpdir / "vga-fmu-fmu-notapid"
    foreign.mkdir()
    alive = tmpdir / f"vga-fmu-fmu-{backends._host()}-{os.getpid()}-abc"  # this process: alive
    alive.mkdir()
    other_host = tmpdir / f"vga-fmu-fmu-elsewhere-{_dead_pid()}-abc"  # may be alive on its host
    other_host.mkdir()
    # and partial output folders beside the output: one of a dead run, others not provably stale
    dead = _dead_pid()
    host = socket.gethostname()
    stale = tmp_path / f".res.tmp-{dead}-abc123"
    stale.mkdir()
    (stale / outdir.PARTIAL).write_text(json.dumps({"pid": dead, "host": host}))
    (stale / "results.csv").write_text("time\n0.0\n")
    unmarked = tmp_path / f".res.tmp-{dead}-xyz"
    unmarked.mkdir()
    (unmarked / "mine.txt").write_text("not this tool's")
    running = tmp_path / f".res.tmp-{os.getpid()}-q1"
    running.mkdir()
    (running / outdir.PARTIAL).write_text(json.dumps({"pid": os.getpid(), "host": host}))
    monkeypatch.setattr("tempfile.tempdir", str(tmpdir))
    run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    assert sorted(p.name for p in tmpdir.iterdir()) == sorted([foreign.name, alive.name, other_host.name])
    assert not stale.exists() and unmarked.is_dir() and running.is_dir()
    assert (out / "results.csv").is_file()


def test_a_run_killed_between_its_renames_gets_its_previous_result_back(tmp_path):
    out = tmp_path / "res"
    run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    before = (out / "results.csv").read_bytes()
    old = tmp_path / f".res.old-{_dead_pid()}-k9"
    os.replace(out, old)  # what a kill -9 right after the first rename leaves
    assert outdir.clean_stale(out) == []
    assert (out / "results.csv").read_bytes() == before and not old.exists()


# --- item 13: sweep workers end when the parent dies

SLOW_POINT = '''
import time

def run(values, scenario):
    time.sleep(float(values.get("sleep", 30)))
    return {"square": values["x"] ** 2}
'''


def _children(pid: int) -> list[int]:
    kids = []
    for stat_file in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat_file.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat_file.parent.name))
    return kids


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return state in ("Z", "X")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM])
def test_sweep_workers_end_when_the_parent_dies(tmp_path, how):
    mod = tmp_path / "mods"
    mod.mkdir()
    (mod / "vga_test_sleepy.py").write_text(SLOW_POINT)
    spec = tmp_path / "slow.yaml"
    spec.write_text(yaml.safe_dump({"name": "slow", "point": "vga_test_sleepy:run", "grid": {"x": [1.0, 2.0, 3.0]}}))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(mod), os.environ.get("PYTHONPATH", "")]))
    cmd = [sys.executable, "-m", "vga_fmu.cli", "sweep", str(spec), "--out", str(tmp_path / "out"),
           "--workers", "2", "--allow-import"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    workers = []
    try:
        for _ in range(400):
            workers = _children(proc.pid)
            if len(workers) >= 2 or proc.poll() is not None:
                break
            time.sleep(0.05)
        assert len(workers) == 2, (workers, proc.poll())
        time.sleep(0.3)
        os.kill(proc.pid, how)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not all(_gone(w) for w in workers):
            time.sleep(0.1)
        assert all(_gone(w) for w in workers), [w for w in workers if not _gone(w)]
        if how == signal.SIGTERM:
            assert proc.returncode == 143 and "terminated (SIGTERM)" in proc.stderr.read()
    finally:
        for w in workers:
            if not _gone(w):
                os.kill(w, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()


# --- item 14: file modes follow the umask

@pytest.fixture
def umask022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def _mode(p: Path) -> int:
    return stat.S_IMODE(p.stat().st_mode)


def test_result_folders_and_files_follow_the_umask(tmp_path, umask022):
    out = tmp_path / "res"
    run_scenario(_scenario(tmp_path, plots=[{"file": "f.png", "y": ["force.F_ref"]}]), backend="direct",
                 out_dir=out)
    assert _mode(out) == 0o755
    assert {p.name: _mode(p) for p in out.iterdir()} == {n: 0o644 for n in ("results.csv", "summary.json", "f.png",
                                                                             "report.html", outdir.MANIFEST)}
    os.umask(0o077)
    run_scenario(_scenario(tmp_path), backend="direct", out_dir=out, plots=False)
    assert _mode(out) == 0o700 and _mode(out / "results.csv") == 0o600 and _mode(out / "report.html") == 0o600


def test_sweep_tables_and_caches_follow_the_umask(tmp_path, umask022):
    sw = S.from_dict({"point": "vga_fmu.sweep:kinematics_point", "grid": {"gamma_deg": [0.0, 10.0]}})
    out = tmp_path / "out"
    S.run(sw, out, workers=1, progress=False)
    files = [out / "sweep.csv", out / "sweep.png", out / S.MARKER] + list((out / "cache").glob("*.json"))
    assert len(files) == 5 and {_mode(f) for f in files} == {0o644}
    assert _mode(out / "cache") == 0o755


def test_built_fmus_follow_the_umask(tmp_path):
    code = ("import os, sys; os.umask(0o022); from vga_fmu.fmi.build import build_one; "
            "print(oct(os.stat(build_one('VgaKinematics', sys.argv[1])).st_mode & 0o777))")
    # a fresh process: the build refuses a process whose pythonfmu came from an FMU already loaded
    got = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert got.stdout.strip() == "0o644", got.stderr


# --- item 15: the point allow-list

EVIL = '''
from pathlib import Path
Path(__file__).with_name("imported").write_text("top-level code ran")

def run(values, scenario):
    return {}
'''


def test_sweep_files_may_name_only_the_packages_point_functions(tmp_path, monkeypatch, capsys):
    (tmp_path / "vga_test_evil.py").write_text(EVIL)
    monkeypatch.syspath_prepend(str(tmp_path))
    for point in ("vga_test_evil:run", "subprocess:run"):
        spec = tmp_path / "evil.yaml"
        spec.write_text(yaml.safe_dump({"point": point, "grid": {"args": ["touch pwned"]}}))
        with pytest.raises(S.SweepError, match=r"point: .* is not one of vga-fmu's own point functions"):
            S.load(spec)
        assert main(["sweep", str(spec), "--out", str(tmp_path / "o")]) == 2
        assert "pass --allow-import" in capsys.readouterr().err
    assert not (tmp_path / "imported").exists() and "vga_test_evil" not in sys.modules
    S.load(_write(tmp_path / "ok.yaml", "vga_test_evil:run"), allow_import=True)
    assert (tmp_path / "imported").exists()
    for own in S.OWN_POINTS:
        S.resolve_point(own)


def _write(p: Path, point: str) -> Path:
    p.write_text(yaml.safe_dump({"point": point, "grid": {"x": [1.0]}}))
    return p


def test_the_trust_model_is_documented():
    for doc in (ROOT / "README.md", ROOT / "docs" / "scenarios.md", ROOT / "docs" / "sweeps.md"):
        text = doc.read_text()
        assert "## Security" in text, doc
    readme = (ROOT / "README.md").read_text().split("## Security", 1)[1]
    assert "code" in readme and "docs/security.md" in readme
    security = (ROOT / "docs" / "security.md").read_text()
    for needle in ("code", "validate", "safe", "divide_by", "--allow-import"):
        assert needle in security, needle
