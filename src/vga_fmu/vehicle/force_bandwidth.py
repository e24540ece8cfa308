"""The force loop's frequency response F_act / F_ref of an actuator FMU, measured through fmpy
(docs/full-vehicle.md, "Model-based ride control").

A built FMU with inputs F_ref (and alpha or travel_rate held at 0: the wishbone at the design
position, the wheel still) is driven by F_ref = F0 + A sin(2 pi f t) at the step h; after
``settle`` periods the fundamental of F_act - F0 over ``cycles`` whole periods (a discrete
Fourier coefficient) gives gain and phase at f:

    G(f) = sum (F_act - F0) e^(-j 2 pi f t_k) / sum A sin(2 pi f t_k) e^(-j 2 pi f t_k)       (B1)

Each frequency is a fresh instance (the same start: holding F0 at rest). The first-order
equivalent bandwidth f_1 (what the ride design's actuator model (D1) takes) is the least-squares
fit of 1 / (1 + j f / f_1) to the measured points below 20 Hz. Host side: fmpy and numpy.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: the frequencies of the documented Bode table [Hz]
BODE_FREQS = (1.0, 2.0, 5.0, 10.0, 20.0)


def measure(fmu_path: str | Path, freqs=BODE_FREQS, amplitude: float = 500.0, F0: float | None = None,
            h: float = 1e-3, settle: int = 3, cycles: int = 4, start: dict | None = None) -> list[dict]:
    """(B1) at each f [Hz]: dicts with f, gain, phase_deg (F_act / F_ref through the FMU at ``fmu_path``)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    vr = {v.name: v for v in md.modelVariables}
    F0 = float(vr["F_ref"].start) if F0 is None else float(F0)
    unzip = extract(str(fmu_path))
    out = []
    try:
        for f in freqs:
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                            instanceName="bode")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.setReal([vr["F_ref"].valueReference], [F0])
            for k, v in (start or {}).items():
                fmu.setReal([vr[k].valueReference], [float(v)])
            fmu.exitInitializationMode()
            T = 1.0 / f
            n_settle = int(round(settle * T / h))
            n_meas = int(round(cycles * T / h))
            t = 0.0
            num = den = 0j
            ref, act = vr["F_ref"].valueReference, vr["F_act"].valueReference
            for k in range(n_settle + n_meas):
                t = k * h
                Fr = F0 + amplitude * math.sin(2 * math.pi * f * t)
                fmu.setReal([ref], [Fr])
                if k >= n_settle:  # F_act at t (the output after the inputs at t are set)
                    Fa = fmu.getReal([act])[0]
                    e = complex(math.cos(2 * math.pi * f * t), -math.sin(2 * math.pi * f * t))
                    num += (Fa - F0) * e
                    den += (Fr - F0) * e
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            fmu.terminate()
            fmu.freeInstance()
            G = num / den
            out.append({"f": float(f), "gain": abs(G), "phase_deg": math.degrees(math.atan2(G.imag, G.real))})
    finally:
        import shutil

        shutil.rmtree(unzip, ignore_errors=True)
    return out


def first_order_bandwidth(points: list[dict], f_max: float = 20.0) -> float:
    """f_1 [Hz] of the least-squares fit of 1 / (1 + j f / f_1) to the measured points up to f_max."""
    pts = [(p["f"], p["gain"] * complex(math.cos(math.radians(p["phase_deg"])), math.sin(math.radians(p["phase_deg"]))))
           for p in points if p["f"] <= f_max]
    grid = np.geomspace(0.5, 500.0, 2000)
    err = [sum(abs(G - 1.0 / (1.0 + 1j * f / f1)) ** 2 for f, G in pts) for f1 in grid]
    return float(grid[int(np.argmin(err))])


#: the force amplitudes of the documented Bode plot [N]
AMPLITUDES = (200.0, 500.0, 1000.0)


def write_bode(fmu_path, out_dir, freqs=(1.0, 2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0), amplitudes=AMPLITUDES) -> Path:
    """Measure (B1) at each amplitude and write ``vga_force_bode.csv`` and ``.png`` into out_dir."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for A in amplitudes:
        for pnt in measure(fmu_path, freqs, amplitude=A):
            rows.append({"amplitude_N": A, **pnt})
    with open(out_dir / "vga_force_bode.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["amplitude_N", "f", "gain", "phase_deg"])
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for A in amplitudes:
        pts = [r for r in rows if r["amplitude_N"] == A]
        f1 = first_order_bandwidth(pts)
        ax1.semilogx([r["f"] for r in pts], [20 * math.log10(r["gain"]) for r in pts], "o-",
                     label=f"{A:.0f} N amplitude (first-order fit {f1:.1f} Hz)")
        ax2.semilogx([r["f"] for r in pts], [r["phase_deg"] for r in pts], "o-")
    ax1.axhline(-3.0, color="0.6", lw=0.8, ls="--")
    ax1.set_ylabel("|F_act / F_ref| [dB]")
    ax1.legend(fontsize=8)
    ax1.grid(True, which="both", alpha=0.3)
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("frequency [Hz]")
    ax2.grid(True, which="both", alpha=0.3)
    fig.suptitle("VgaActuator FMU: force loop F_act / F_ref (alpha = 0, around m_l g)")
    fig.tight_layout()
    fig.savefig(out_dir / "vga_force_bode.png", dpi=110)
    plt.close(fig)
    return out_dir / "vga_force_bode.csv"


if __name__ == "__main__":
    import sys

    if len(sys.argv) != 3:
        raise SystemExit("usage: python -m vga_fmu.vehicle.force_bandwidth FMU OUT_DIR")
    print(write_bode(sys.argv[1], sys.argv[2]))
