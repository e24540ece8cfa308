"""The sweep engine: grid/list points, validation, cache and resume, errors, plot, CLI."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml

from vga_fmu import sweep as S

KIN = "vga_fmu.sweep:kinematics_point"


def write_sweep(path: Path, doc: dict) -> Path:
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def kin_sweep(**extra):
    doc = {"name": "kin", "point": KIN,
           "grid": {"alpha_deg": [-15.0, 0.0, 15.0], "gamma_deg": [-90.0, -30.0, 0.0, 30.0, 90.0]}}
    doc.update(extra)
    return S.from_dict(doc)


def test_grid_is_the_cartesian_product_then_the_list():
    sw = S.from_dict({"point": KIN, "fixed": {"l_b": 0.05},
                      "grid": {"alpha_deg": [0, 15], "gamma_deg": [-90, 0, 90]},
                      "points": [{"alpha_deg": -15, "gamma_deg": 45}]})
    assert [(p["alpha_deg"], p["gamma_deg"]) for p in sw.points] == [
        (0, -90), (0, 0), (0, 90), (15, -90), (15, 0), (15, 90), (-15, 45)]
    assert all(p["l_b"] == 0.05 for p in sw.points)
    assert sw.keys == ["l_b", "alpha_deg", "gamma_deg"]
    assert sw.varying == ["alpha_deg", "gamma_deg"]
    several = S.from_dict({"point": KIN, "grid": [{"alpha_deg": [0], "gamma_deg": [-90, 90]},
                                                  {"alpha_deg": [15, -15], "gamma_deg": [0]}]})
    assert [(p["alpha_deg"], p["gamma_deg"]) for p in several.points] == [(0, -90), (0, 90), (15, 0), (-15, 0)]
    with pytest.raises(S.SweepError, match=r"grid\[1\]: must be a non-empty mapping"):
        S.from_dict({"point": KIN, "grid": [{"alpha_deg": [0]}, {}]})


def test_malformed_sweeps_name_the_file_and_key(tmp_path):
    path = write_sweep(tmp_path / "bad.yaml", {
        "point": "no_such_module_xyz:f", "grid": {"a": [], "b": [1, [2]]}, "colour": "red",
        "plot": {"shape": 1}, "scenario": "missing.yaml"})
    with pytest.raises(S.SweepError) as e:
        S.load(path, allow_import=True)
    msgs = e.value.problems
    assert all(m.startswith(f"{path}: ") for m in msgs)
    text = "\n".join(msgs)
    for needle in ("colour: unknown key", "scenario: file not found", "point: cannot import",
                   "grid.a: must be a non-empty list", "grid.b[1]: must be a number",
                   "plot.shape: unknown key"):
        assert needle in text, needle
    with pytest.raises(S.SweepError, match="plot.x: 'zz' is not a key"):
        S.from_dict({"point": KIN, "grid": {"gamma_deg": [0.0]}, "plot": {"x": "zz"}})
    with pytest.raises(S.SweepError, match="no points"):
        S.from_dict({"point": KIN})
    with pytest.raises(S.SweepError, match="required by the default point function"):
        S.from_dict({"grid": {"a": [1]}})


def test_run_writes_table_in_point_order_and_plot(tmp_path):
    sw = kin_sweep(plot={"x": "gamma_deg", "y": ["F_act_N", "M_d_Nm"]})
    res = S.run(sw, tmp_path, workers=2, progress=False)
    rows = S.read_table(tmp_path / "sweep.csv")
    assert [(float(r["alpha_deg"]), float(r["gamma_deg"])) for r in rows] == [
        (p["alpha_deg"], p["gamma_deg"]) for p in sw.points]
    assert res.columns[:2] == ["alpha_deg", "gamma_deg"] and "F_act_N" in res.columns
    r = rows[sw.points.index({"alpha_deg": 0.0, "gamma_deg": 90.0})]
    assert float(r["F_act_N"]) == pytest.approx(350 * 9.81 * (0.075 + 0.05) / 0.075)
    assert (tmp_path / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    assert len(list((tmp_path / "cache").glob("*.json"))) == len(sw.points)
    assert res.computed == len(sw.points) and res.cached == 0
    again = S.run(sw, tmp_path, workers=2, progress=False)
    assert again.computed == 0 and again.cached == len(sw.points)
    page = (tmp_path / "report.html").read_text()  # the sweep's report: the table and the plot inline
    assert "F_act_N" in page and "data:image/png;base64," in page and "src=\"http" not in page


def test_interrupted_sweep_resumes_to_the_same_table(tmp_path):
    sw = kin_sweep()
    straight = tmp_path / "straight"
    S.run(sw, straight, workers=2, progress=False)
    resumed = tmp_path / "resumed"
    seen = []

    def stop_after_4(i, status, res):
        seen.append(i)
        if len(seen) == 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        S.run(sw, resumed, workers=2, progress=False, on_point=stop_after_4)
    assert not (resumed / "sweep.csv").exists()  # no partial table
    assert len(list((resumed / "cache").glob("*.json"))) == 4
    res = S.run(sw, resumed, workers=2, progress=False)
    assert res.cached == 4 and res.computed == len(sw.points) - 4
    assert (resumed / "sweep.csv").read_bytes() == (straight / "sweep.csv").read_bytes()


def test_cache_key_follows_values_point_scenario_and_code(tmp_path, monkeypatch):
    scen = tmp_path / "s.yaml"
    scen.write_text("a: 1\n")
    sw = S.from_dict({"point": KIN, "scenario": "s.yaml", "grid": {"gamma_deg": [0.0]}}, base_dir=tmp_path)
    k1 = S.point_key(sw, sw.points[0], S.scenario_digest(sw.scenario))
    assert k1 == S.point_key(sw, dict(sw.points[0]), S.scenario_digest(sw.scenario))
    assert k1 != S.point_key(sw, {"gamma_deg": 1.0}, S.scenario_digest(sw.scenario))
    with monkeypatch.context() as m:
        m.setattr(S.cache, "code_digest", lambda: "another version of the package")
        assert k1 != S.point_key(sw, sw.points[0], S.scenario_digest(sw.scenario))
    assert k1 == S.point_key(sw, sw.points[0], S.scenario_digest(sw.scenario))
    scen.write_text("a: 2\n")
    assert k1 != S.point_key(sw, sw.points[0], S.scenario_digest(sw.scenario))
    sw2 = S.from_dict({"point": "vga_fmu.sweep:kinematics_point", "grid": {"gamma_deg": [0.0]}})
    sw2.point = "other:fn"
    assert S.point_key(sw2, sw2.points[0], None) != S.point_key(sw, sw.points[0], None)


def test_a_corrupt_cache_file_is_recomputed(tmp_path):
    sw = kin_sweep()
    S.run(sw, tmp_path / "a", workers=1, progress=False)
    victim = sorted((tmp_path / "a" / "cache").glob("*.json"))[0]
    victim.write_text("{not json")
    res = S.run(sw, tmp_path / "a", workers=1, progress=False)
    assert res.computed == 1 and res.cached == len(sw.points) - 1
    assert json.loads(victim.read_text())["metrics"]


SLOW_POINT = textwrap.dedent("""
    import math, time

    def run(values, scenario):
        if values.get("fail"):
            raise RuntimeError("this point fails on purpose")
        time.sleep(values.get("sleep", 0.0))
        x = values["x"]
        return {"square": x * x, "root": math.sqrt(x)}
""")


@pytest.fixture
def slow_module(tmp_path, monkeypatch):
    mod = tmp_path / "mods"
    mod.mkdir()
    (mod / "vga_test_slowpoint.py").write_text(SLOW_POINT)
    monkeypatch.syspath_prepend(str(mod))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(mod), os.environ.get("PYTHONPATH", "")]))
    return env


def test_failed_points_are_reported_not_cached(tmp_path, slow_module):
    sw = S.from_dict({"point": "vga_test_slowpoint:run", "grid": {"x": [1.0, 4.0]},
                      "points": [{"x": 9.0, "fail": True}]})
    out = tmp_path / "out"
    res = S.run(sw, out, workers=2, progress=False)
    assert list(res.errors) == [2] and "fails on purpose" in res.errors[2]
    rows = S.read_table(out / "sweep.csv")
    assert [r["error"] for r in rows] == ["", "", "RuntimeError: this point fails on purpose"]
    assert rows[1]["root"] == "2.0" and rows[2]["root"] == ""
    assert len(list((out / "cache").glob("*.json"))) == 2


def test_cli_ctrl_c_then_resume(tmp_path, slow_module):
    """SIGINT to `vga-fmu sweep` mid-run: exit 130, no table, finished points cached; a rerun completes."""
    # 0.6 s a point, two workers: 2.4 s of points still to run when the second is cached. The child
    # may inherit SIGINT ignored (a CI job started in the background): the sweep handles it itself
    doc = {"name": "slow", "point": "vga_test_slowpoint:run",
           "fixed": {"sleep": 0.6}, "grid": {"x": [float(i) for i in range(1, 11)]},
           "plot": {"x": "x", "y": "square"}}
    spec = write_sweep(tmp_path / "slow.yaml", doc)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vga_fmu.cli", "sweep", str(spec), "--out", str(out), "--workers", "2", "--allow-import"]
    proc = subprocess.Popen(cmd, env=slow_module, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for _ in range(600):  # bounded wait for two finished points
            if len(list((out / "cache").glob("*.json"))) >= 2 or proc.poll() is not None:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err
    assert not (out / "sweep.csv").exists()
    n_cached = len(list((out / "cache").glob("*.json")))
    assert 2 <= n_cached < 10
    done = subprocess.run(cmd, env=slow_module, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"{10 - n_cached} run, {n_cached} from cache" in done.stdout
    straight = S.run(S.load(spec, allow_import=True), tmp_path / "straight", workers=2, progress=False)
    assert (out / "sweep.csv").read_bytes() == straight.table.read_bytes()
    assert "slow: [" in done.stderr  # the progress bar


DASK_DRIVER = textwrap.dedent("""
    import json, sys
    from distributed import LocalCluster
    from vga_fmu import sweep as S

    if __name__ == "__main__":
        doc, out = json.loads(sys.argv[1]), sys.argv[2]
        with LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                          dashboard_address=":0") as cluster:
            res = S.run(S.from_dict(doc), out, dask=cluster.scheduler_address, progress=False)
            print("computed", res.computed, "workers", len(cluster.workers))
""")


@pytest.mark.e2e  # starts a Dask cluster: 9 s
def test_dask_cluster_gives_the_local_table(tmp_path):
    """The same sweep on a dask.distributed.LocalCluster(n_workers=2, processes=True): the same table.

    The cluster and the sweep's client run in a fresh interpreter started by the
    test (as `vga-fmu sweep --dask` would), not in the pytest process, whose
    earlier tests load FMUs into it; bounded by a timeout so a stuck cluster fails
    the test instead of hanging it.
    """
    pytest.importorskip("distributed")
    doc = {"name": "kin", "point": KIN,
           "grid": {"alpha_deg": [-15.0, 0.0, 15.0], "gamma_deg": [-90.0, -30.0, 0.0, 30.0, 90.0]}}
    local = S.run(S.from_dict(doc), tmp_path / "local", workers=2, progress=False)
    driver = tmp_path / "dask_driver.py"
    driver.write_text(DASK_DRIVER)
    proc = subprocess.run([sys.executable, str(driver), json.dumps(doc), str(tmp_path / "dask")],
                          capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "computed 15 workers 2" in proc.stdout
    assert (tmp_path / "dask" / "sweep.csv").read_bytes() == local.table.read_bytes()

ROOT = Path(__file__).resolve().parent.parent
FIG11 = ROOT / "scenarios" / "fig11_force_tracking.yaml"


def test_default_point_runs_the_master_with_overrides(tmp_path, fmu_paths):
    sw = S.from_dict({"scenario": str(FIG11), "fixed": {"simulation.stop_time": 0.12},
                      "grid": {"drive.friction": [True, False]}, "metrics": ["mean_power", "energy"]})
    res = S.run(sw, tmp_path, workers=2, progress=False)
    rows = S.read_table(tmp_path / "sweep.csv")
    assert res.columns == ["simulation.stop_time", "drive.friction", "mean_power", "energy"]
    from vga_fmu.cosim import run_scenario

    ref = run_scenario(str(FIG11), overrides={"simulation.stop_time": 0.12, "drive.friction": False})
    assert float(rows[1]["energy"]) == ref.metrics["energy"]
    assert float(rows[0]["energy"]) > float(rows[1]["energy"])  # friction costs energy


def test_default_point_overrides_are_checked_before_anything_runs(tmp_path):
    with pytest.raises(S.SweepError) as e:
        S.from_dict({"scenario": str(FIG11), "grid": {"drive.frictio": [True], "simulation.stop_time": [0.12345]}})
    text = "\n".join(e.value.problems)
    assert "VgaDrive has no variable 'frictio'" in text and "does not divide the stop time" in text
    assert not list(tmp_path.iterdir())


def test_dask_without_workers_is_an_error_not_a_hang(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed")
    from vga_fmu.sweep.executors import DaskRunner

    monkeypatch.setattr(DaskRunner, "WORKER_TIMEOUT", 1.0)
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=":0") as cluster:
        with pytest.raises(RuntimeError, match="no Dask worker joined"):
            S.run(kin_sweep(), tmp_path, dask=cluster.scheduler_address, progress=False)
    assert not (tmp_path / "sweep.csv").exists()


ODD_POINT = textwrap.dedent("""
    def run(values, scenario):
        x = values["x"]
        if x == 1.0:
            return {"y": float("nan"), "z": float("inf")}
        if x == 2.0:
            return {"y": "two", "z": 2.0}
        if x == 3.0:
            return {"z": 3.0}
        return {"y": x, "z": -float("inf")}
""")


def test_non_finite_metrics_are_cached_as_markers_and_reused(tmp_path, monkeypatch):
    """NaN and infinities are written as the strings nan/inf/-inf and read back as the same floats;
    a metric that is not a number, or a declared metric missing, fails the point naming it."""
    mod = tmp_path / "mods"
    mod.mkdir()
    (mod / "vga_test_oddpoint.py").write_text(ODD_POINT)
    monkeypatch.syspath_prepend(str(mod))
    sw = S.from_dict({"point": "vga_test_oddpoint:run", "grid": {"x": [1.0, 2.0, 3.0, 4.0]}, "metrics": ["y", "z"]})
    first = S.run(sw, tmp_path / "out", workers=1, progress=False)
    assert sorted(first.errors) == [1, 2]
    assert "metric 'y'" in first.errors[1] and "not a number" in first.errors[1]
    assert "no metric 'y'" in first.errors[2]
    entries = {json.loads(p.read_text())["values"]["x"]: json.loads(p.read_text())["metrics"]
               for p in (tmp_path / "out" / "cache").glob("*.json")}
    assert entries == {1.0: {"y": "nan", "z": "inf"}, 4.0: {"y": 4.0, "z": "-inf"}}
    table1 = (tmp_path / "out" / "sweep.csv").read_bytes()
    again = S.run(sw, tmp_path / "out", workers=1, progress=False)
    assert again.cached == 2 and sorted(again.errors) == [1, 2]
    assert (tmp_path / "out" / "sweep.csv").read_bytes() == table1
    assert b"nan,inf" in table1 and b"4.0,-inf" in table1


def test_a_folder_being_written_by_a_sweep_is_refused_to_another(tmp_path):
    sw = kin_sweep()
    out = tmp_path / "out"
    out.mkdir()
    holder = S.FolderLock(out, "kin")
    try:
        with pytest.raises(S.OutputError, match="being written by"):
            S.run(sw, out, workers=1, progress=False)
    finally:
        holder.release()
    S.run(sw, out, workers=1, progress=False)  # free again
    with pytest.raises(S.OutputError, match="holds the sweep 'kin'"):
        S.run(S.from_dict({"name": "other", "point": KIN, "grid": {"gamma_deg": [0.0]}}), out, progress=False)


def test_eta_comes_from_the_rate_of_this_run_only(monkeypatch):
    """No ETA until `warm` points finished in this run; then points left / rate between the first
    and the latest point of this run (cached points are done, never part of the rate)."""
    import io

    from vga_fmu.sweep import engine

    now = [0.0]
    monkeypatch.setattr(engine.time, "monotonic", lambda: now[0])
    out = io.StringIO()
    bar = engine.Progress(10, done=4, label="t", stream=out, warm=3)  # 4 points from the cache
    for t in (100.0, 101.0):  # the first point of this run 100 s after the start (workers starting)
        now[0] = t
        bar.update()
        bar._last = -10.0  # print every update
    assert bar.eta() is None and "eta" not in out.getvalue()
    now[0] = 102.0
    bar.update()  # 3 in this run, rate (3 - 1) / (102 - 100) = 1 point/s, 3 left
    assert bar.eta() == pytest.approx(3.0)
    assert out.getvalue().splitlines()[-1].endswith("7/10 points,   102 s elapsed, eta     3 s")


SHIP_SCENARIO = """
name: shipped
wiring: ../wirings/my_actuator.yaml
components:
  kinematics: {step_multiple: 4}
  force: {step_multiple: 4}
  angle: {step_multiple: 4}
inputs:
  kinematics.alpha: 0.0
  force.F_ref: {table: {file: ../data/f_ref.csv, column: F_ref, time_column: time}}
simulation: {stop_time: 0.02, step: 1.0e-4}
record: {interval: 1.0e-4, variables: [force.F_ref, kinematics.F_act, drive.P_elec]}
summary:
  rms_force_error: {rms: [kinematics.F_act, force.F_ref], from: 0.01}
  energy: {integral: drive.P_elec}
"""


def _start(cmd, cwd, env, hide=None):
    """Start a Dask process in ``cwd``; with ``hide``, in a mount namespace where that folder is an empty tmpfs."""
    if hide is not None:
        cmd = ["unshare", "--mount", "--propagation", "private", "sh", "-c",
               f'mount -t tmpfs none "{hide}" && exec "$@"', "sh"] + cmd
    return subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _can_hide(folder: Path) -> bool:
    try:
        return subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c",
                               f'mount -t tmpfs none "{folder}"'], capture_output=True, timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@pytest.mark.e2e  # starts a Dask cluster: 13 s of CPU, 100 s of waiting
def test_dask_workers_get_the_files_a_point_needs(tmp_path, fmu_paths):
    """A real scheduler and two workers, each a process of its own started in an empty folder, on a
    2-point sweep whose scenario, wiring, input table and FMUs exist only in the sweep's folder: the
    files are shipped (content-addressed, cached per worker) and the table equals the local one.
    Where the test may (root, `unshare`), the workers run in a mount namespace in which the sweep's
    folder is an empty tmpfs: they cannot read those files at all."""
    pytest.importorskip("distributed")
    import shutil

    proj = tmp_path / "proj"
    for sub in ("scen", "wirings", "data", "fmus", "sweeps"):
        (proj / sub).mkdir(parents=True)
    (proj / "scen" / "s.yaml").write_text(SHIP_SCENARIO)
    shutil.copy(ROOT / "src" / "vga_fmu" / "cosim" / "wiring" / "actuator.yaml", proj / "wirings" / "my_actuator.yaml")
    (proj / "data" / "f_ref.csv").write_text("time,F_ref\n0.0,3433.5\n0.01,3533.5\n0.02,3433.5\n")
    for p in fmu_paths.values():
        shutil.copy(p, proj / "fmus" / p.name)
    doc = {"name": "shipped", "scenario": "../scen/s.yaml", "grid": {"drive.friction": [True, False]},
           "metrics": ["rms_force_error", "energy"]}
    write_sweep(proj / "sweeps" / "ship.yaml", doc)
    env = dict(os.environ)
    local = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "sweep", "sweeps/ship.yaml", "--out", "local",
                            "--workers", "1"], cwd=proj, env=env, capture_output=True, text=True, timeout=300)
    assert local.returncode == 0, local.stderr
    dask = Path(sys.executable).with_name("dask")
    hide = proj if _can_hide(proj) else None
    procs = [_start([str(dask), "scheduler", "--scheduler-file", str(tmp_path / "sched.json"), "--port", "0",
                     "--dashboard-address", ":0", "--no-show"], tmp_path, env)]
    try:
        for _ in range(300):
            if (tmp_path / "sched.json").is_file():
                break
            time.sleep(0.1)
        address = json.loads((tmp_path / "sched.json").read_text())["address"]
        for w in ("w1", "w2"):
            (tmp_path / w).mkdir()
            procs.append(_start([str(dask), "worker", address, "--nthreads", "1", "--nworkers", "1",
                                 "--no-nanny", "--dashboard-address", ":0", "--local-directory", str(tmp_path / w)],
                                tmp_path / w, dict(env, VGA_FMU_WORKER_CACHE=str(tmp_path / w / "cache")), hide))
        driver = ("import sys; from distributed import Client; c = Client(sys.argv[1]); "
                  "c.wait_for_workers(2, timeout=120); print(len(c.scheduler_info()['workers']))")
        ready = subprocess.run([sys.executable, "-c", driver, address], capture_output=True, text=True, timeout=180)
        assert ready.stdout.strip() == "2", ready.stderr[-2000:]
        run = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "sweep", "sweeps/ship.yaml", "--out", "dask",
                              "--dask", address], cwd=proj, env=env, capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr[-3000:]
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    assert "2 run, 0 from cache" in run.stdout
    assert (proj / "dask" / "sweep.csv").read_bytes() == (proj / "local" / "sweep.csv").read_bytes()
    shipped = {"scen/s.yaml", "wirings/my_actuator.yaml", "data/f_ref.csv"} | {f"fmus/{p.name}" for p in fmu_paths.values()
                                                                               if p.stem in ("VgaKinematics", "VgaDrive")}
    used = [w for w in ("w1", "w2") if (tmp_path / w / "cache" / "trees").is_dir()]
    assert used, "no worker laid out the shipped files"
    for w in used:
        trees = list((tmp_path / w / "cache" / "trees").iterdir())
        assert len(trees) == 1  # both points of a worker share one tree
        have = {str(p.relative_to(trees[0])) for p in trees[0].rglob("*") if p.is_file()}
        assert shipped <= have, sorted(have)
        assert all(len(b.name) == 64 for b in (tmp_path / w / "cache" / "blobs").iterdir())
    print("workers hidden from the sweep's folder:", hide is not None)


def test_road_point_sets_class_and_speed_of_every_iso8608_input():
    """road.class / road.speed_kmh reach all twelve road inputs of the three-car scenario; the rear
    delay keeps the wheelbase (delay x speed); class C at 80 km/h is the scenario file itself."""
    scen = str(ROOT / "scenarios" / "full_car_iso8608_C.yaml")
    from vga_fmu.cosim.yamlread import read

    same, ov = S.road_scenario({"road.class": "C", "road.speed_kmh": 80, "simulation.stop_time": 6.0}, scen)
    assert same["inputs"] == read(Path(scen))["inputs"] and ov == {"simulation.stop_time": 6.0}
    doc, _ = S.road_scenario({"road.class": "A", "road.speed_kmh": 120}, scen)
    iso = {k: v["iso8608"] for k, v in doc["inputs"].items()}
    # three cars and the two controllers' road inputs (the model-based law's tyre deflections)
    assert len(iso) == 20 and all(s["class"] == "A" and s["speed_kmh"] == 120.0 for s in iso.values())
    rear = [s for k, s in iso.items() if k.endswith(("RL", "RR"))]
    assert len(rear) == 10 and all(s["delay"] * 120.0 / 3.6 == pytest.approx(2.888, abs=1e-4) for s in rear)
    assert all("delay" not in s for k, s in iso.items() if k.endswith(("FL", "FR")))
    with pytest.raises(S.SweepError, match="road.class / road.speed_kmh need an input"):
        S.from_dict({"point": "vga_fmu.sweep:road_point", "scenario": str(FIG11), "grid": {"road.class": ["A"]}})


def test_the_map_report_takes_its_power_columns_from_the_sweep_file(tmp_path):
    from vga_fmu.cosim.yamlread import read
    from vga_fmu.sweep import report

    names = report.power_names(ROOT / "sweeps" / "full_car_map.yaml")
    assert names["vga"] == "vga_bus_power_mean" and names["em"] == "em_bus_power_mean"
    assert names["em_RR"] == "em_bus_power_RR"
    moved = tmp_path / "m.yaml"
    moved.write_text((ROOT / "sweeps" / "full_car_map.yaml").read_text().replace(
        "&vga_power vga_bus_power_mean", "&vga_power vga_power_mean").replace(
        "../scenarios/", str(ROOT / "scenarios") + "/"))
    assert report.power_names(moved)["vga"] == "vga_power_mean"
    doc = read(moved)  # the labels and the plot follow the anchor: the name is in one place
    assert doc["labels"]["vga_power_mean"]["unit"] == "W" and "vga_power_mean" in doc["metrics"]
    assert "vga_power_mean" in doc["plot"]["y"][1]["y"] and "vga_bus_power_mean" not in str(doc)


@pytest.mark.e2e  # 8 s
def test_paper_refuses_a_fig12_folder_of_another_sweep(tmp_path):
    """`vga-fmu paper --fig12-sweep` into a Fig. 12 folder another sweep wrote: exit 2 and one line, no traceback."""
    (tmp_path / "out" / "fig12_sweep").mkdir(parents=True)
    (tmp_path / "out" / "fig12_sweep" / S.MARKER).write_text(json.dumps({"sweep": "fig12_power"}))
    write_sweep(tmp_path / "my.yaml", {"name": "my_fig12", "scenario": str(ROOT / "scenarios" / "fig12_power.yaml"),
                                       "point": "vga_fmu.analysis.power:power_point",
                                       "grid": {"f_Hz": [1.0], "amplitude_divisor": [10]}})
    proc = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "paper", "--only", "12", "--fig12-sweep", "my.yaml",
                           "--out", "out"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert "--out: output folder out/fig12_sweep holds the sweep 'fig12_power'" in proc.stderr
    assert sorted(p.name for p in (tmp_path / "out" / "fig12_sweep").iterdir()) == [S.MARKER]


def test_scenario_point_spreads_an_energy_split_into_numbers(monkeypatch):
    """An energy_split metric (a mapping of audit terms) becomes one number per term, so a sweep
    over a full-car scenario keeps its table numeric (the map's scenario has two splits)."""
    import types

    import vga_fmu.cosim as cosim
    from vga_fmu.sweep.points import scenario_point

    fake = types.SimpleNamespace(metrics={"vga_power_mean": 116.6,
                                          "vga_energy_split": {"bus": 1229.2, "friction": 1035.1, "closure": 2.5e-5}})
    monkeypatch.setattr(cosim, "run_scenario", lambda scenario, overrides: fake)
    assert scenario_point({}, "x.yaml") == {"vga_power_mean": 116.6, "vga_energy_split.bus": 1229.2,
                                            "vga_energy_split.friction": 1035.1, "vga_energy_split.closure": 2.5e-5}


def test_a_folder_a_sweep_is_starting_to_write_is_not_foreign(tmp_path):
    """Between a starting sweep's write probe and its marker, a second sweep started at the same time
    does not take the folder for someone else's: it goes on to the lock, which names the first."""
    from vga_fmu.sweep.cache import MARKER, check_out_dir

    out = tmp_path / "out"
    (out / "cache").mkdir(parents=True)
    (out / "cache" / ".probe-1234").write_text("")
    (out / f".{MARKER}.k3j_x9.tmp").write_text("{}")
    check_out_dir(out, "b")  # accepted
    (out / "notes.txt").write_text("mine")
    with pytest.raises(S.OutputError, match=r"holds files this tool did not write \(notes.txt\)"):
        check_out_dir(out, "b")
