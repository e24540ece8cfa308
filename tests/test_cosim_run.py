"""The co-simulation master end to end: both backends, the paper's Fig. 11, semantics, errors, files."""

import argparse
import copy
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from vga_fmu.actuator import simulate
from vga_fmu.checks import format_line
from vga_fmu.cosim import CosimError, load_scenario, run_scenario
from vga_fmu.cosim import backends as B

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"
FIG11 = SCENARIOS / "fig11_force_tracking.yaml"
SINGLE_RATE = {"kinematics.step_multiple": 1, "force.step_multiple": 1, "angle.step_multiple": 1}
#: fmu and direct run the same Python classes; only the FMI layer differs
AGREE_RTOL = 1e-9


@pytest.fixture(scope="module")
def fmu_dir(fmu_paths):
    return Path(next(iter(fmu_paths.values()))).parent


@pytest.fixture(scope="module")
def fig11(fmu_dir):
    return {b: run_scenario(FIG11, backend=b, fmu_dir=fmu_dir) for b in ("fmu", "direct")}


def _max_rel_diff(a, b):
    worst = 0.0
    for name in a.dtype.names:
        scale = 1.0 + np.max(np.abs(b[name]))
        worst = max(worst, float(np.max(np.abs(a[name] - b[name]))) / scale)
    return worst


def _assert_agree(res):
    a, b = res["fmu"].data, res["direct"].data
    assert a.dtype.names == b.dtype.names and a.shape == b.shape
    assert _max_rel_diff(a, b) <= AGREE_RTOL
    for name, v in res["direct"].metrics.items():
        assert res["fmu"].metrics[name] == pytest.approx(v, rel=AGREE_RTOL, abs=1e-9)


#: the default tier's backend agreement: every shipped scenario, its first SHORT_STOP seconds
SHORT_STOP = 0.2


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.stem)
def test_fmu_and_direct_backends_agree_on_the_first_steps(path, fmu_dir):
    """Each scenario's wiring, parameters and signals, shortened to SHORT_STOP s (no summary, expect, plots:
    their windows lie in the full run); the full runs with their expect: sections are the e2e test below."""
    spec = yaml.safe_load(path.read_text())
    for section in ("summary", "expect", "plots"):
        spec.pop(section, None)
    spec["simulation"]["stop_time"] = min(SHORT_STOP, float(spec["simulation"]["stop_time"]))
    res = {b: run_scenario(spec, backend=b, fmu_dir=fmu_dir, base_dir=path.parent) for b in ("fmu", "direct")}
    _assert_agree(res)
    assert float(res["fmu"]["time"][-1]) == pytest.approx(spec["simulation"]["stop_time"])


@pytest.mark.e2e
@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.stem)
def test_fmu_and_direct_backends_agree(path, fmu_dir, fig11):
    if path == FIG11:
        res = fig11
    else:
        res = {b: run_scenario(path, backend=b, fmu_dir=fmu_dir) for b in ("fmu", "direct")}
    _assert_agree(res)
    # the shipped scenario keeps its own expect: section, run in full, on both backends
    for backend, r in res.items():
        assert r.passed, (backend, [format_line(c) for c in r.expectations if not c.ok])


def test_gauss_seidel_equals_the_in_process_cascade(fmu_dir):
    """Single rate at 1e-4 s: the master's ordering gives Actuator.control_step's numbers exactly."""
    res = run_scenario(FIG11, backend="fmu", fmu_dir=fmu_dir, overrides=SINGLE_RATE)
    ref = simulate(lambda t: 3433.5 + 200.0 * math.sin(2 * math.pi * 10.0 * t), lambda t: 0.0, 0.2, 1e-4)
    n = len(ref["time"])  # the master also gives t = stop_time
    for col, key in (("kinematics.F_act", "F_act"), ("drive.P_elec", "P_elec"), ("current.U", "U"),
                     ("force.gamma_ref", "gamma_ref"), ("drive.I", "I")):
        np.testing.assert_allclose(res[col][:n], ref[key], rtol=1e-12, atol=1e-9)
    e = np.array(ref["F_act"]) - np.array(ref["F_ref"])
    assert res.metrics["rms_force_error"] == pytest.approx(np.sqrt(np.mean(e[1000:] ** 2)), rel=1e-12)


def test_fig11_matches_the_paper(fig11):
    """Close tracking of 200 N at 10 Hz from standstill; power within about +-2 kW once started."""
    r = fig11["fmu"]
    m = r.metrics
    assert m["rms_force_error"] < 10.0  # < 5 % of the 200 N amplitude after the first period
    assert m["max_force_error"] < 20.0
    t, p = r["time"], r["drive.P_elec"]
    started = t >= 0.05  # after the start transient (first half period)
    assert np.all(np.abs(p[started]) < 2000.0)
    assert np.max(np.abs(p)) < 3000.0  # the start transient peaks near 2.9 kW
    assert 0.0 < m["mean_power"] < 1000.0
    # the force follows the reference: amplitude and phase within a few per cent
    late = t >= 0.1
    f = r["kinematics.F_act"][late] - 3433.5
    assert np.max(f) == pytest.approx(200.0, rel=0.05) and np.min(f) == pytest.approx(-200.0, rel=0.05)


def test_halving_the_step_changes_the_rms_error_by_under_5_percent(fig11):
    half = run_scenario(FIG11, backend="direct", overrides={"simulation.step": 5e-5})
    full = fig11["direct"].metrics["rms_force_error"]
    assert abs(half.metrics["rms_force_error"] / full - 1.0) < 0.05


def test_multi_rate_stays_close_to_single_rate(fig11):
    single = run_scenario(FIG11, backend="direct", overrides=SINGLE_RATE)
    multi = fig11["direct"]
    assert multi.metrics["rms_force_error"] == pytest.approx(single.metrics["rms_force_error"], rel=0.03)
    late = single["time"] >= 0.1
    assert np.max(np.abs(multi["kinematics.F_act"] - single["kinematics.F_act"])[late]) < 5.0
    assert multi.metrics["mean_power"] == pytest.approx(single.metrics["mean_power"], rel=0.01)


def _doc(**changes):
    doc = yaml.safe_load(FIG11.read_text())
    doc.pop("plots")
    doc.pop("summary")
    doc.pop("expect")  # bounds on the summary's metrics
    doc["record"]["variables"] = ["force.F_ref", "force.F_act", "kinematics.F_act", "angle.gamma",
                                  "drive.gamma", "drive.M_fric", "drive.P_elec"]
    doc.update(changes)
    return doc


def test_recorded_inputs_show_the_delay_of_each_algorithm():
    gs = run_scenario(_doc(simulation={"stop_time": 0.02, "step": 1e-4}), backend="direct", overrides=SINGLE_RATE)
    np.testing.assert_array_equal(gs["force.F_act"], gs["kinematics.F_act"])  # same instant
    ja = run_scenario(_doc(simulation={"stop_time": 0.02, "step": 1e-4, "algorithm": "jacobi"}),
                      backend="direct", overrides=SINGLE_RATE)
    np.testing.assert_array_equal(ja["force.F_act"][1:], ja["kinematics.F_act"][:-1])  # one base step late
    np.testing.assert_array_equal(ja["angle.gamma"][1:], ja["drive.gamma"][:-1])
    assert not np.array_equal(ja["kinematics.F_act"], gs["kinematics.F_act"])
    assert ja.summary["connection_delays"]["kinematics.F_act -> force.F_act"] == "one base step"


def test_multi_rate_holds_slow_inputs_between_their_points():
    r = run_scenario(_doc(simulation={"stop_time": 0.02, "step": 1e-4}), backend="direct")
    g_in, g = r["angle.gamma"], r["drive.gamma"]  # angle runs at 4 x the base step
    assert np.all(g_in[101:104] == g_in[100]) and np.all(g_in[105:108] == g_in[104])
    np.testing.assert_array_equal(g_in[::4], g[::4])
    assert len(set(g[100:104])) == 4  # the drive moves at the base step


def test_events_change_parameters_and_signals(fmu_dir):
    doc = _doc(simulation={"stop_time": 0.1, "step": 1e-4},
               events=[{"time": 0.05, "set": {"drive.friction": False}},
                       {"time": 0.06, "inputs": {"force.F_ref": 3600.0}}])
    for backend in ("fmu", "direct"):
        r = run_scenario(doc, backend=backend, fmu_dir=fmu_dir)
        t = r["time"]
        assert np.any(r["drive.M_fric"][t < 0.05] != 0.0)
        assert np.all(r["drive.M_fric"][t >= 0.05 - 1e-12] == 0.0)
        assert np.all(r["force.F_ref"][t >= 0.06 - 1e-12] == 3600.0)
        assert np.all(r["force.F_ref"][t < 0.06 - 1e-12] != 3600.0)
        assert r.summary["events_applied"] == [{"time": pytest.approx(0.05), "set": "drive.friction",
                                                 "value": False}]


def test_fmu_by_path_equals_contract_name(fmu_dir, tmp_path):
    doc = _doc(simulation={"stop_time": 0.01, "step": 1e-4})
    a = run_scenario(doc, fmu_dir=fmu_dir)
    doc2 = copy.deepcopy(doc)
    doc2["components"]["kinematics"] = {"fmu": str(fmu_dir / "VgaKinematics.fmu"), "step_multiple": 4}
    b = run_scenario(doc2, fmu_dir=fmu_dir)
    assert _max_rel_diff(a.data, b.data) == 0.0
    assert b.scenario.components["kinematics"].contract is False


def _bad(stop=0.1):
    doc = _doc(simulation={"stop_time": stop, "step": 1e-4})
    doc["inputs"]["kinematics.alpha"] = {"step": {"time": 0.05, "before": 0.0, "after": 1.0}}  # > 45 deg
    return doc


@pytest.mark.parametrize("backend", ["fmu", "direct"])
def test_a_refused_step_stops_the_run_naming_component_time_and_reason(backend, fmu_dir):
    with pytest.raises(CosimError) as e:
        run_scenario(_bad(), backend=backend, fmu_dir=fmu_dir)
    err = e.value
    assert err.component == "kinematics" and err.time == pytest.approx(0.05)
    assert "input alpha = 1.0 is outside its range" in str(err)
    assert str(err).startswith("component kinematics at t = 0.05 s: ")


class _Closes:
    def __init__(self, monkeypatch, cls):
        self.names = []
        orig = cls.close

        def close(comp):
            self.names.append(comp.name)
            orig(comp)

        monkeypatch.setattr(cls, "close", close)


def test_every_fmu_is_freed_on_error_and_on_ctrl_c(monkeypatch, fmu_dir, tmp_path):
    closes = _Closes(monkeypatch, B.FmuComponent)
    with pytest.raises(CosimError):
        run_scenario(_bad(), fmu_dir=fmu_dir, out_dir=tmp_path / "out")
    assert sorted(closes.names) == sorted(["kinematics", "force", "angle", "current", "drive"])
    assert B._LOGS == {}
    closes.names.clear()

    def interrupt(k, n):
        if k > n // 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scenario(_doc(simulation={"stop_time": 0.01, "step": 1e-4}), fmu_dir=fmu_dir, progress=interrupt,
                     out_dir=tmp_path / "out")
    assert len(closes.names) == 5
    assert not (tmp_path / "out").exists()
    assert [p.name for p in tmp_path.iterdir()] == []


def test_results_written_whole_or_not_at_all(fmu_dir, tmp_path, monkeypatch):
    out = tmp_path / "res"
    good = run_scenario(FIG11, backend="direct", out_dir=out)
    assert sorted(p.name for p in out.iterdir()) == [".vga-fmu-result.json", "fig11.png", "report.html",
                                                     "results.csv", "summary.json"]
    before = (out / "results.csv").read_bytes()
    # a failing run leaves the previous results as they were, and no partial folder
    with pytest.raises(CosimError):
        run_scenario(_bad(), backend="direct", out_dir=out)
    assert (out / "results.csv").read_bytes() == before
    # a failure while writing (here: the plots) leaves no partial results.csv either
    from vga_fmu.cosim import plots

    def broken(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(plots, "write_plots", broken)
    fresh = tmp_path / "fresh"
    with pytest.raises(RuntimeError):
        run_scenario(FIG11, backend="direct", out_dir=fresh)
    assert not fresh.exists()
    with pytest.raises(RuntimeError):
        run_scenario(FIG11, backend="direct", out_dir=out)
    assert (out / "results.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]  # no temporary folders left
    # the CSV: time + one column per recorded variable, the values of the run
    with open(out / "results.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time"] + good.scenario.record
    assert len(rows) == 1 + 2001
    np.testing.assert_allclose([float(r[2]) for r in rows[1:]], good["kinematics.F_act"], rtol=1e-11)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["metrics"]["rms_force_error"] == pytest.approx(good.metrics["rms_force_error"], rel=1e-12)
    assert summary["order"] == ["kinematics", "force", "angle", "current", "drive"]


def test_output_folder_with_foreign_files_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="holds files this tool did not write"):
        run_scenario(FIG11, backend="direct", out_dir=tmp_path)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def _cli(argv):
    from vga_fmu.cli.cosim import add_parser

    ap = argparse.ArgumentParser(prog="vga-fmu")
    add_parser(ap.add_subparsers(dest="command", required=True))
    args = ap.parse_args(argv)
    return args.func(args)


def test_cli_run_validate_info(tmp_path, fmu_dir, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # shortened, the run still writes its results; the expectations made for 0.2 s (a whole period's
    # mean power and energy) fail, and the run says so with exit 1
    assert _cli(["run", str(FIG11), "--fmu-dir", str(fmu_dir), "-q", "--set", "simulation.stop_time=0.12"]) == 1
    out = capsys.readouterr().out
    assert "rms_force_error" in out
    assert "FAIL   expect.mean_power" in out and "PASS   expect.rms_force_error" in out
    assert (tmp_path / "results" / "fig11_force_tracking" / "fig11.png").is_file()  # default DIR
    assert _cli(["validate", str(FIG11)]) == 0
    assert "kinematics -> force -> angle -> current -> drive" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text(FIG11.read_text().replace("step: 1.0e-4", "step: 3.0e-4"))
    assert _cli(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: simulation.step: step 0.0003 s does not divide the stop time 0.2 s" in err
    assert _cli(["run", str(bad), "--fmu-dir", str(fmu_dir)]) == 2
    capsys.readouterr()
    assert _cli(["info", str(fmu_dir / "VgaDrive.fmu")]) == 0
    out = capsys.readouterr().out
    assert "P_elec" in out and "U" in out and "(no feedthrough)" in out
    assert _cli(["info", "VgaNothing"]) == 2


def test_a_run_after_fmpys_own_simulate_fmu_with_a_logger_in_the_same_process(fmu_dir, tmp_path):
    """fmpy's native log proxy calls the last logger registered in the process; simulate_fmu(logger=f)
    registers one for its call and frees it. The master registers its own again at each component it
    opens, so a run after such a call logs (here VgaActuator's warning for an F_ref out of its range)
    and ends normally; before, the FMU's first warning ended the process (SIGSEGV). In a fresh
    process with only fmpy and the package, from another folder."""
    import subprocess
    import sys
    import textwrap

    scenario = {"name": "log_after_fmpy", "components": {"act": {"fmu": "VgaActuator"}},
                "inputs": {"act.F_ref": 100.0, "act.alpha": 0.0},
                "simulation": {"stop_time": 0.01, "step": 1e-3}}
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(scenario))
    code = textwrap.dedent(f"""
        import gc, warnings
        import fmpy
        from vga_fmu.cosim import run_scenario
        warnings.simplefilter("ignore")
        run_scenario("s.yaml", fmu_dir={str(fmu_dir)!r})
        def mine(*args):
            pass
        fmpy.simulate_fmu({str(fmu_dir / "VgaActuator.fmu")!r}, stop_time=0.002, logger=mine,
                          start_values={{"F_ref": 100.0}})
        del mine
        gc.collect()
        run_scenario("s.yaml", fmu_dir={str(fmu_dir)!r})
        print("second run ended")
        """)
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "second run ended" in r.stdout, (r.returncode, r.stderr[-2000:])
