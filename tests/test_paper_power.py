"""Figs. 11 and 12 through the master and the FMUs (a reduced Fig. 12 grid), and `vga-fmu paper`.

The references are closed forms from Table II literals: without friction at
alpha = 0 (no disturbance moment) the mean electrical power over whole periods
is the copper loss of the current that accelerates the arm inertia,
R/2 (J_r A w^2 / (i K))^2 for gamma = A sin(w t); friction adds about the
LuGre steady-state power, mean of (F_c + s2 |omega_m|) |omega_m|.
"""

import csv
import math

import numpy as np
import pytest

from vga_fmu.analysis import paper, power

K, R, I_GEAR, J_R, U_MAX = 0.1, 0.13, 59.0, 0.70, 42.0
F_C, S2 = 0.2, 4e-3

REDUCED_GRID = [
    {"f_Hz": [1.0, 5.0, 10.0], "amplitude_divisor": [1], "friction": [True, False], "alpha_deg": [0.0]},
    {"f_Hz": [1.0, 5.0, 10.0], "amplitude_divisor": [3], "friction": [False], "alpha_deg": [0.0]},
    {"f_Hz": [10.0], "amplitude_divisor": [1], "friction": [True], "alpha_deg": [15.0]},
]


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory, fmu_paths):
    out = tmp_path_factory.mktemp("paper")
    sw = power.fig12_sweep(grid=REDUCED_GRID)
    res = paper.write_paper(out, figures=("11", "12"), workers=2, fig12_sweep=sw, progress=False)
    return out, res["summary"], sw


def table(out):
    with open(out / "fig12.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {(float(r["f_Hz"]), float(r["amplitude_divisor"]), r["friction"] == "true", float(r["alpha_deg"])): r
            for r in rows}


def test_window_covers_whole_periods_after_the_settling_time():
    for f in (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0):
        t0, t1 = power.window(f)
        n = (t1 - t0) * f
        assert t0 == power.SETTLE_S == 1.0 and abs(n - round(n)) < 1e-9 and n >= 1 - 1e-9 and t1 - t0 >= 0.2 - 1e-12
    assert power.window(0.1)[1] == pytest.approx(11.0)  # 0.1 Hz: one period, no settling periods


def test_amplitude_is_the_fig7_working_range():
    assert math.degrees(power.amplitude(0.1)) == pytest.approx(90.0)
    speed = U_MAX / (K * I_GEAR)
    assert power.amplitude(5.0) == pytest.approx(speed / (2 * math.pi * 5.0))
    assert power.amplitude(5.0, 3) == pytest.approx(speed / (2 * math.pi * 5.0) / 3)


def test_force_reference_follows_the_steady_state_force():
    sig = power.force_reference(10.0, math.radians(5.0), 0.0, 0.1)["table"]
    t, v = np.array(sig["time"]), np.array(sig["values"])
    w = 350 * 9.81
    expected = w * (1 + 0.05 / 0.075 * np.sin(math.radians(5.0) * np.sin(2 * math.pi * 10 * t)))
    np.testing.assert_allclose(v, expected, rtol=1e-12)  # (11) at alpha = 0 is linear in sin(gamma)


@pytest.mark.e2e  # the 13-point Fig. 12 sweep and Fig. 11 through the master: 30 s
def test_fig12_without_friction_is_the_inertial_copper_loss(paper_run):
    out, _, _ = paper_run
    rows = table(out)
    for div in (1, 3):
        p = []
        for f in (1.0, 5.0, 10.0):
            r = rows[(f, float(div), False, 0.0)]
            A = float(r["A_deg"]) * math.pi / 180
            w = 2 * math.pi * f
            ref = R / 2 * (J_R * A * w * w / (I_GEAR * K)) ** 2
            assert float(r["P_mean_W"]) == pytest.approx(ref, rel=0.15), (f, div)
            p.append(float(r["P_mean_W"]))
        assert p[0] < p[1] < p[2], f"mean power without friction does not grow with frequency (A/{div})"


@pytest.mark.e2e  # the 13-point Fig. 12 sweep and Fig. 11 through the master: 30 s
def test_fig12_friction_dominates_below_10_hz(paper_run):
    out, summary, _ = paper_run
    rows = table(out)
    for f in (1.0, 5.0):
        share = float(rows[(f, 1.0, True, 0.0)]["friction_share"])
        assert share > 0.5, f
        assert summary["fig12"][f"friction_share_{f:g}Hz"] == pytest.approx(share)
    for f in (1.0, 5.0, 10.0):
        with_f = float(rows[(f, 1.0, True, 0.0)]["P_mean_W"])
        without = float(rows[(f, 1.0, False, 0.0)]["P_mean_W"])
        W = I_GEAR * float(rows[(f, 1.0, True, 0.0)]["A_deg"]) * math.pi / 180 * 2 * math.pi * f
        fric = F_C * W * 2 / math.pi + S2 * W * W / 2  # mean LuGre steady-state power over a sine
        assert with_f - without == pytest.approx(fric, rel=0.15), f


@pytest.mark.e2e  # the 13-point Fig. 12 sweep and Fig. 11 through the master: 30 s
def test_fig12_regeneration_and_alpha(paper_run):
    out, summary, _ = paper_run
    rows = table(out)
    for r in rows.values():
        assert float(r["P_mean_no_regen_W"]) >= float(r["P_mean_W"]) - 1e-9
        assert float(r["P_min_W"]) <= float(r["P_mean_W"]) <= float(r["P_max_W"])
    a0 = float(rows[(10.0, 1.0, True, 0.0)]["P_mean_W"])
    a15 = float(rows[(10.0, 1.0, True, 15.0)]["P_mean_W"])
    assert abs(a15 - a0) / a0 < 0.2  # section V: alpha has a limited effect at the maximum amplitude
    assert summary["fig12"]["alpha_effect_max_relative_from_1Hz"] == pytest.approx(abs(a15 - a0) / a0)
    assert summary["fig12"]["alpha_effect_max_abs_W"] == pytest.approx(abs(a15 - a0))


@pytest.mark.e2e  # the 13-point Fig. 12 sweep and Fig. 11 through the master: 30 s
def test_fig11_through_the_master(paper_run):
    out, summary, _ = paper_run
    n = summary["fig11"]
    assert n["rms_force_error"] < 0.1 * 200.0  # tracked closely: RMS error under 10 % of the amplitude
    assert -2500.0 < n["min_power_after_first_period"] and n["peak_power_after_first_period"] < 2500.0
    with open(out / "fig11.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["time_s", "F_ref_N", "F_act_N", "P_elec_W"]
    assert float(rows[-1]["time_s"]) == pytest.approx(0.2, abs=2e-4)


@pytest.mark.e2e  # the 13-point Fig. 12 sweep and Fig. 11 through the master: 30 s
def test_paper_files_and_resume(paper_run):
    out, _, sw = paper_run
    for name in ("fig11.csv", "fig11.png", "fig12.csv", "fig12.png", "fig12_no_regen.png", "fig12_alpha.png",
                 "summary.json", "fig12_sweep/sweep.csv", "fig12_sweep/sweep.png"):
        assert (out / name).stat().st_size > 0, name
    before = (out / "fig12.csv").read_bytes()
    again = paper.write_paper(out, figures=("12",), workers=2, fig12_sweep=sw, progress=False)
    assert (out / "fig12.csv").read_bytes() == before  # every point from the cache, same table
    assert again["summary"]["fig12"]
    with open(out / "fig12_sweep" / "sweep.csv", newline="") as f:  # the table read back as text
        text_rows = list(csv.reader(f))
    d = power.fig12_table(text_rows[0], text_rows[1:])
    j = text_rows[0].index("friction")
    assert list(d["friction"]) == [r[j] == "true" for r in text_rows[1:]]
    assert np.nanmax(d["friction_share"]) > 0.5


def test_paper_cli_library_figures(tmp_path, capsys):
    from vga_fmu.cli import main

    assert main(["paper", "--out", str(tmp_path), "--only", "4,5,7"]) == 0
    printed = capsys.readouterr().out
    for n in (4, 5, 7):
        assert (tmp_path / f"fig{n}.png").exists() and (tmp_path / f"fig{n}.csv").exists()
        assert f"fig{n}.png" in printed
    assert main(["paper", "--out", str(tmp_path), "--only", "8"]) == 2
