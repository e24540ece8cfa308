"""Every plot the product makes: labelled axes with units, a legend where there are several series,
one colour per car, the below-floor sentence instead of noise; the plot helpers against independent
references; honest progress (ETA from the measured rate)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from vga_fmu import plotstyle as S
from vga_fmu.analysis import plots as P
from vga_fmu.analysis import power
from vga_fmu.cosim import load_scenario
from vga_fmu.cosim.metrics import compute
from vga_fmu.cosim.plots import running_rms, welch_psd, write_plots
from vga_fmu.progress import Eta, format_eta
from vga_fmu.vehicle.comfort import weight

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
UNIT = re.compile(r"\[[^\]]+\]")


def synthetic(sc, scale: float = 1.0) -> np.ndarray:
    """A result array of ``sc``'s recorded variables: distinct sines plus a drift, times ``scale``."""
    h = sc.record_interval * sc.step
    n = sc.n_steps // sc.record_interval + 1
    t = np.arange(n) * h
    data = np.zeros(n, dtype=[("time", float)] + [(r, float) for r in sc.record])
    data["time"] = t
    for i, r in enumerate(sc.record):
        data[r] = scale * ((1 + i) * np.sin(2 * np.pi * (0.7 + 0.3 * i) * t) + 0.1 * i * t)
    return data


def check_axes(png: Path) -> list[dict]:
    """Assert what a reviewer checks on each visible axes of ``png``; return its metadata."""
    meta = S.read_axes_metadata(png)
    assert meta, f"{png.name}: no axes metadata (not written by vga_fmu.plotstyle.save)"
    for ax in meta:
        where = f"{png.name}: axes {ax['title']!r}"
        if ax["bars"]:
            assert ax["xticklabels"] and all(ax["xticklabels"]), f"{where}: unlabelled bars"
        else:
            assert UNIT.search(ax["xlabel"]), f"{where}: x label {ax['xlabel']!r} without a unit"
        assert UNIT.search(ax["ylabel"]), f"{where}: y label {ax['ylabel']!r} without a unit"
        if ax["series"] > 1:
            assert len(ax["legend"]) >= ax["series"], f"{where}: {ax['series']} series, legend {ax['legend']}"
        assert not ax["only_a_note"], f"{where}: a panel that only holds a note {ax['texts']}"
        assert not ax["legend_over_data"], f"{where}: a legend over the data"
        assert not ax["hidden_curves"], f"{where}: curves hidden under others {ax['hidden_curves']}"
    return meta


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_scenario_plot_is_labelled(tmp_path, path):
    sc = load_scenario(path)
    files = write_plots(sc, synthetic(sc), tmp_path)
    assert [f.name for f in files] == [p.file for p in sc.plots]
    for f in files:
        check_axes(f)


def test_car_colours_are_the_same_in_every_plot(tmp_path):
    seen: dict = {}
    for path in SCENARIOS:
        sc = load_scenario(path)
        for plot in sc.plots:
            for panel in plot.panels:
                for lb, y in zip(panel["labels"] or panel["y"], panel["y"]):
                    car = S.car_of(lb, y)
                    if car and not panel.get("bars") and not S.corner_of(lb, y):
                        seen.setdefault(car, set()).add(S.series_colour(lb, y))
    assert set(seen) >= {"passive", "vga", "em"}
    assert all(len(c) == 1 for c in seen.values()), seen
    assert len({next(iter(c)) for c in seen.values()}) == len(seen)  # one colour each, all different


def test_below_floor_panels_say_so(tmp_path):
    sc = load_scenario(ROOT / "scenarios" / "full_car_cornering.yaml")
    data = synthetic(sc)
    for y in ("passive.pitch", "car.pitch", "em_car.pitch"):
        data[y] = 1e-8 * np.sin(data["time"] * 40.0)  # numerical noise, as the cornering run gives
    files = write_plots(sc, data, tmp_path)
    meta = check_axes(tmp_path / "cornering_attitude.png")
    (roll,) = meta  # the pitch panel is not drawn: a line under the figure says why
    assert not roll["below_floor"] and roll["series"] == 3 and roll["ylabel"] == "roll [mrad]"
    (note,) = S.read_plot_notes(tmp_path / "cornering_attitude.png")
    assert note.startswith("no pitch (< 0.001 mrad; largest |value| 1e-5 mrad: numerical noise)")
    assert len(files) == len(sc.plots)


def test_coinciding_curves_stay_visible_and_units_scale(tmp_path):
    """Two cars with the same roll: markers keep both visible; the roll is drawn in mrad."""
    sc = load_scenario(ROOT / "scenarios" / "full_car_cornering.yaml")
    data = synthetic(sc)
    data["em_car.roll"] = data["car.roll"]
    write_plots(sc, data, tmp_path)
    (roll, *_) = check_axes(tmp_path / "cornering_attitude.png")
    assert roll["series"] == 3 and not roll["hidden_curves"]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], "-", label="a")
    ax.plot([0, 1], [0, 1], "-", label="b")  # the same look: the check sees it
    assert S.axes_metadata(fig)[0]["hidden_curves"] == [["a", "b"]]
    plt.close(fig)


@pytest.mark.e2e  # every paper figure drawn: 4 s
def test_paper_figures_are_labelled(tmp_path):
    from vga_fmu.analysis import figures as F

    f = np.array([(0.1 * k, 1.0, fr, a, 10.0, 5.0 + k, 4.0 + k) for k in range(1, 6)
                  for fr in (True, False) for a in (0.0, -15.0, 15.0)] +
                 [(0.1 * k, d, fr, 0.0, 10.0 / d, 3.0 + k, 2.0 + k) for k in range(1, 6)
                  for fr in (True, False) for d in (3.0, 10.0)],
                 dtype=[("f_Hz", float), ("amplitude_divisor", float), ("friction", bool), ("alpha_deg", float),
                        ("A_deg", float), ("P_mean_W", float), ("P_mean_no_regen_W", float)])
    t = np.linspace(0, 0.2, 201)
    fig11 = np.zeros(t.size, dtype=[("time_s", float), ("F_act_N", float), ("F_ref_N", float), ("P_elec_W", float)])
    fig11["time_s"], fig11["F_ref_N"] = t, 3433.5 + 200 * np.sin(20 * np.pi * t)
    fig11["F_act_N"], fig11["P_elec_W"] = fig11["F_ref_N"] - 5, 500 * np.sin(40 * np.pi * t)
    w = np.linspace(0, 1500, 50)
    fig6 = np.zeros(100, dtype=[("branch", "U8"), ("omega_m_rpm", float), ("M_fric_Nm", float),
                                ("M_fric_steady_Nm", float)])
    fig6["branch"][:50], fig6["branch"][50:] = "rising", "falling"
    fig6["omega_m_rpm"] = np.concatenate([w, w[::-1]])
    fig6["M_fric_Nm"] = fig6["M_fric_steady_Nm"] = 0.3 + 1e-4 * fig6["omega_m_rpm"]
    pngs = [P.plot_fig4(F.fig4(), tmp_path / "fig4.png"), P.plot_fig5(F.fig5(), tmp_path / "fig5.png"),
            P.plot_fig6(fig6, tmp_path / "fig6.png"), P.plot_fig7(F.fig7(), tmp_path / "fig7.png"),
            P.plot_fig11(fig11, tmp_path / "fig11.png"), P.plot_fig12(f, tmp_path / "fig12.png"),
            P.plot_fig12(f, tmp_path / "fig12_no_regen.png", metric="P_mean_no_regen_W"),
            P.plot_fig12_alpha(f, tmp_path / "fig12_alpha.png")]
    for p in pngs:
        check_axes(p)
    # Fig. 12 says what A is, on the plot
    from PIL import Image

    assert "A (maximum)" in S.read_axes_metadata(tmp_path / "fig12.png")[0]["legend"]
    assert P.A_NOTE.startswith("A: the largest arm-angle amplitude")
    with Image.open(tmp_path / "fig12.png") as im:
        assert im.size[1] > 400  # the note is inside the saved figure (bbox includes it)
    assert power.FIG12_FIELDS[:4] == ("f_Hz", "amplitude_divisor", "friction", "alpha_deg")


def test_running_rms_ends_at_the_summary_metrics():
    """The running-RMS panels end at the numbers summary.json gives (the metrics module, independently)."""
    sc = load_scenario(ROOT / "scenarios" / "quarter_car_iso8608_C.yaml")
    data = synthetic(sc)
    values, _ = compute(sc, data)
    t = data["time"]
    # the metrics average over [from, stop): the running value one sample before the stop time
    assert running_rms(data["passive.travel"], t, 2.0)[1][-2] == pytest.approx(values["travel_rms_passive"],
                                                                               rel=1e-9)
    wk = weight(data["car.a_s"], float(t[1] - t[0]))
    assert running_rms(wk, t, 2.0)[1][-2] == pytest.approx(values["body_acc_wk_rms_active"], rel=1e-9)


def test_welch_psd_parseval_and_peak():
    dt, a, f0 = 1e-3, 0.3, 12.5
    t = np.arange(0, 20, dt)
    x = a * np.sin(2 * np.pi * f0 * t)
    f, psd = welch_psd(x, dt, segment=2.0)
    assert f[np.argmax(psd)] == pytest.approx(f0, abs=f[1])
    assert np.sum(psd) * f[1] == pytest.approx(a * a / 2, rel=0.02)  # the variance of the sine


def test_eta_from_the_measured_rate_only():
    clock = iter([0.0, 1.0, 3.0, 10.0]).__next__
    eta = Eta(100, clock=clock)
    assert eta.update(0) is None  # the first point starts the measurement
    assert eta.update(10) is None  # too early (1 s)
    assert eta.update(30) == pytest.approx(70 * 3 / 30)
    assert eta.update(100) == 0.0
    # a resume: 50 points from the cache before the first update do not enter the rate
    clock = iter([0.0, 4.0]).__next__
    eta = Eta(100, clock=clock)
    eta.update(50)
    assert eta.update(60) == pytest.approx(40 * 4 / 10)
    assert format_eta(None) == "ETA -" and format_eta(72.4) == "ETA 1 min 12 s" and format_eta(8) == "ETA 8 s"


def test_panel_view_keys_are_checked(tmp_path):
    from vga_fmu.cosim.problems import ScenarioError

    import yaml

    doc = yaml.safe_load((ROOT / "scenarios" / "quarter_car_bump.yaml").read_text())
    doc["plots"][0]["panels"][0].update(show="spectrum", window=[2.0, 1.0], floor=-1)
    doc["plots"][0]["columns"] = 0
    with pytest.raises(ScenarioError) as e:
        load_scenario(doc, base_dir=ROOT / "scenarios")
    msg = str(e.value)
    for key in ("plots[0].columns", "show", "window", "floor"):
        assert key in msg, msg


def test_reference_png_few_large_panels_constants_in_text(fmu_paths, tmp_path):
    """vga-fmu reference's PNG: one panel per unit, no curve hidden, the constant signals named."""
    from vga_fmu.reference import write_reference

    files = write_reference(fmu_paths["VgaActuator"], tmp_path)
    png = next(f for f in files if f.suffix == ".png")
    meta = check_axes(png)
    assert 4 <= len(meta) <= 12
    (note,) = S.read_plot_notes(png)
    assert note.startswith("constant over the run:") and "alpha = 0 rad (input)" in note
    assert "E_dump = 0 J (output)" in note and "saturated = 0 1 (output)" in note


def test_numbers_on_plots_read_plainly_and_rms_scales_to_the_axis_unit(tmp_path):
    """Bar and audit labels as a reader writes them (1020, not 1.02e+03); a running RMS in mm of a
    travel in m is 1000 times the metric; a clipped panel names the peaks' unit."""
    assert [S.number_text(v) for v in (1020.4, 27.7, 0.0025, -4.7e-6, 0.0, -0.013, 5385.2)] == [
        "1020", "27.7", "0.0025", "-4.7e-6", "0", "-0.013", "5385"]
    sc = load_scenario(ROOT / "scenarios" / "full_car_iso8608_C.yaml")
    data = synthetic(sc, scale=1e-3)
    from vga_fmu.cosim.plots import _clip, _panel_series

    panel = next(p for plot in sc.plots for p in plot.panels if p.get("ylabel") == "travel FL [mm]")
    t, series, _x, ylabel, _ = _panel_series(sc, data, panel)
    assert ylabel == "RMS of travel FL [mm]"
    values, _ = compute(sc, data)
    assert series[1][-2] == pytest.approx(1e3 * values["travel_rms_FL_active"], rel=1e-9)
    write_plots(sc, data, tmp_path)
    for meta in check_axes(tmp_path / "iso8608_C_energy.png"):  # the bars' value labels
        assert meta["texts"] and not any("e+" in txt for txt in meta["texts"]), meta["texts"]
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    x = np.linspace(0.0, 1.0, 1001)
    y = np.zeros_like(x)
    y[500] = 1130.0  # one short peak above the rest
    assert _clip(ax, [y + np.sin(20 * np.pi * x)], x, " W") == "short peaks off scale: up to 1130 W at 0.5 s"
    plt.close(fig)
