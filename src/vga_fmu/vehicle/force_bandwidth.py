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
