"""``vga-fmu paper``: regenerate the paper's figures (PNG + CSV) and their key numbers.

Figs. 4, 5 and 7 are computed from the library, Fig. 6 is simulated through
the ``VgaDrive`` FMU, Fig. 11 runs the master's ``fig11_force_tracking``
scenario through the five FMUs, and Fig. 12 is a sweep of co-simulations
(:mod:`vga_fmu.analysis.power`). Every file is written whole or not at all;
``summary.json`` collects the numbers docs/paper-comparison.md quotes.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from . import figures as F
from ..files import write_json_atomic, write_structured_csv

FIGURES = ("4", "5", "6", "7", "11", "12")


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def numbers_fig4(d) -> dict:
    a0 = d[np.isclose(d["alpha_deg"], 0.0)]
    return {"F_act_alpha0_min_N": float(a0["F_act_N"].min()), "F_act_alpha0_max_N": float(a0["F_act_N"].max()),
            "F_act_alpha0_gamma0_N": float(a0[np.isclose(a0["gamma_deg"], 0.0)]["F_act_N"][0]),
            "F_act_min_N": float(d["F_act_N"].min()), "F_act_max_N": float(d["F_act_N"].max()),
            "c_eff_min_N_per_mm": float(d["c_eff_N_per_mm"].min()),
            "c_eff_max_N_per_mm": float(d["c_eff_N_per_mm"].max())}


def numbers_fig5(d) -> dict:
    i = int(np.argmax(np.abs(d["M_d_Nm"])))
    return {"M_d_abs_max_Nm": float(abs(d["M_d_Nm"][i])), "M_d_abs_max_alpha_deg": float(d["alpha_deg"][i]),
            "M_d_abs_max_gamma_deg": float(d["gamma_deg"][i]),
            "M_d_alpha15_gamma0_Nm": float(F.worst_disturbance_moment())}


def numbers_fig6(d) -> dict:
    i = int(np.argmax(d["omega_m_rpm"]))
    rising = d[d["branch"] == "rising"]
    low = rising[rising["omega_m_rpm"] < 100]
    return {"M_fric_at_1500rpm_Nm": float(d["M_fric_Nm"][i]),
            "M_fric_steady_at_1500rpm_Nm": float(d["M_fric_steady_Nm"][i]),
            "M_fric_rising_peak_below_100rpm_Nm": float(low["M_fric_Nm"].max()),
            "M_fric_min_above_100rpm_Nm": float(d[d["omega_m_rpm"] > 100]["M_fric_Nm"].min())}


def numbers_fig7(d) -> dict:
    f1, f2 = F.corner_frequencies()
    _, f2w = F.corner_frequencies(M_fric=F.FIG7_FRICTION_NM, M_d=F.worst_disturbance_moment())
    return {"corner_gamma_max_voltage_Hz": f1, "corner_voltage_current_Hz": f2,
            "corner_voltage_current_worst_Hz": f2w,
            "A_range_at_10Hz_deg": float(math.degrees(F.working_range(10.0)))}


def _build_stage(figures, step) -> float:
    """Build the FMUs the chosen figures run (missing or stale ones) as a stage of its own; its seconds."""
    from ..fmi.build import build_all, is_stale

    names = set()
    if "6" in figures:
        names.add("VgaDrive")
    if "11" in figures or "12" in figures:
        from ..cosim import load_scenario
        from .power import project_file

        for f in ("fig11_force_tracking.yaml", "fig12_power.yaml"):
            sc = load_scenario(project_file("scenarios", f))
            names.update(c.model for c in sc.components.values() if c.contract)
    fmu_dir = Path.cwd() / "fmus"
    stale = sorted(n for n in names if is_stale(fmu_dir / f"{n}.fmu"))
    if not stale:
        return 0.0
    t = time.monotonic()
    step(f"build: {len(stale)} FMU(s) ({', '.join(stale)}) into {fmu_dir}")
    build_all(fmu_dir, stale, progress=lambda _m: None)
    seconds = time.monotonic() - t
    step(f"build: done in {seconds:.1f} s (not counted in the figures' times)")
    return seconds


def write_paper(out, figures=FIGURES, workers=None, dask=None, progress: bool = True,
                fig12_sweep=None) -> dict:
    """Write ``figN.csv`` + ``figN.png`` for the chosen figures and ``summary.json`` into ``out``.

    ``fig12_sweep``: a sweep file (or :class:`vga_fmu.sweep.Sweep`) replacing
    ``sweeps/fig12_power.yaml``, e.g. a smaller grid. The Fig. 12 points are
    cached in ``out/fig12_sweep/``: an interrupted run resumes there.
    """
    from . import plots as P  # matplotlib: only when figures are drawn

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {}
    written: list[Path] = []
    t0 = time.monotonic()

    def step(msg):
        if progress:
            _log(f"[{time.monotonic() - t0:6.1f} s] {msg}")

    library_figures = (
        ("4", "Fig. 4: F_act and c_eff vs gamma", F.fig4, P.plot_fig4, numbers_fig4),
        ("5", "Fig. 5: M_d vs gamma", F.fig5, P.plot_fig5, numbers_fig5),
        ("6", "Fig. 6: friction vs speed through the VgaDrive FMU", F.fig6, P.plot_fig6, numbers_fig6),
        ("7", "Fig. 7: working range", F.fig7, P.plot_fig7, numbers_fig7),
    )
    built = _build_stage(figures, step)
    t0 += built  # the build is its own stage: the figures' times start after it
    for key, label, compute, plot, numbers in library_figures:
        if key in figures:
            step(label)
            d = compute()
            written += [write_structured_csv(out / f"fig{key}.csv", d), plot(d, out / f"fig{key}.png")]
            summary[f"fig{key}"] = numbers(d)
    if "11" in figures:
        from . import power

        step("Fig. 11: the fig11_force_tracking scenario through the five FMUs")
        d, numbers = power.fig11()
        written += [write_structured_csv(out / "fig11.csv", d), P.plot_fig11(d, out / "fig11.png")]
        summary["fig11"] = numbers
    if "12" in figures:
        from . import power

        step("Fig. 12: mean power sweep (co-simulations through the master)")
        sw = fig12_sweep
        if sw is not None and not hasattr(sw, "points"):
            sw = power.fig12_sweep(sw)
        d, numbers = power.fig12(out / "fig12_sweep", sweep=sw, workers=workers, dask=dask,
                                 progress=progress)
        written += [write_structured_csv(out / "fig12.csv", d), P.plot_fig12(d, out / "fig12.png"),
                    P.plot_fig12(d, out / "fig12_no_regen.png", metric="P_mean_no_regen_W"),
                    P.plot_fig12_alpha(d, out / "fig12_alpha.png")]
        summary["fig12"] = numbers
    written.append(write_json_atomic(out / "summary.json", summary))
    from ..report import write_paper_report

    written.append(write_paper_report(out, fmu_dir=Path.cwd() / "fmus"))
    step(f"done: {len(written)} files in {out}")
    return {"files": written, "summary": summary}
