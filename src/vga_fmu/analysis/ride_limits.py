"""What holds the EM car's model-based law back on a rough road at speed: the controller's force
bounds and the 48 V bus (docs/ride-control.md, section 4).

    python -m vga_fmu.analysis.ride_limits        # the table of docs/ride-control.md (about 2 min)

Each case is a point of the comfort map (:func:`vga_fmu.sweep.points.ride_run`, the direct
backend: the same slave classes as the FMUs) of ``scenarios/full_car_iso8608_C.yaml``; over the
metrics' window (from 2 s) and per corner of the EM car it measures the share of the time the
controller's reference sits on its bound ([F_min, F_max] of (C6), the VGA's force range at
alpha = 0, which the EM car's controller shares), the share of the time the winding's voltage is
at the drive's limit ((M2a) of :mod:`vga_fmu.vehicle.em_actuator`: min(U_max_em, U_bus - (2 R_on +
R_series) |I|), within 0.1 V: the recorded U was set at the last current sample) and the RMS of
F_ref - F_act. The ``unlimited`` case
lifts the drives' voltage and bus-current limits (U_bus, U_max_em 2 kV, I_bus_max 1 kA).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..parameters import Geometry, default
from ..vehicle.full_car import CORNERS
from ..vehicle.skyhook import F_range

SCENARIO = Path(__file__).resolve().parents[3] / "scenarios" / "full_car_iso8608_C.yaml"

#: (label, road class, speed [km/h], overrides)
CASES = (
    ("shipped", "A", 120.0, {}),
    ("shipped", "C", 120.0, {}),
    ("unlimited", "C", 120.0, {f"em_{c}.{k}": v for c in CORNERS
                               for k, v in (("U_bus", 2000.0), ("U_max_em", 2000.0), ("I_bus_max", 1000.0))}),
    ("shipped", "C", 80.0, {}),
)


def em_limits(road_class: str, speed_kmh: float, overrides: dict | None = None, scenario=SCENARIO,
              t_from: float = 2.0) -> dict:
    """One case: the seat Wk ratio of the EM car to the passive car and, per corner, ``bound`` (share of
    the time F_ref is at F_min or F_max), ``voltage`` (share at the drive's voltage limit),
    ``track_rms`` (RMS of F_ref - F_act [N]) and ``ref_std`` (standard deviation of F_ref [N])."""
    from ..sweep.points import ride_run

    values = {"road.class": road_class, "road.speed_kmh": speed_kmh, **(overrides or {})}
    rec = [f"em_{c}.{n}" for c in CORNERS for n in ("U", "I", "F_act")] + [f"em_ctl.F_ref_{c}" for c in CORNERS]
    run = ride_run(values, str(scenario), backend="direct", record=rec)
    d = run.data
    m = d["time"] >= t_from - 1e-12
    F_min, F_max = F_range(Geometry(), default("gamma_max"))
    tol = 1e-6 * F_max
    out = {"seat_wk_ratio": run.metrics["seat_wk_rms_em"] / run.metrics["seat_wk_rms_passive"]}
    ov = overrides or {}
    for c in CORNERS:
        par = {k: float(ov.get(f"em_{c}.{k}", default(k))) for k in ("U_max_em", "U_bus", "R_on", "R_series")}
        Fr, Fa, U, I = (d[f"{n}"][m] for n in (f"em_ctl.F_ref_{c}", f"em_{c}.F_act", f"em_{c}.U", f"em_{c}.I"))
        U_lim = np.minimum(par["U_max_em"], par["U_bus"] - (2.0 * par["R_on"] + par["R_series"]) * np.abs(I))
        out[c] = {"bound": float(np.mean((Fr <= F_min + tol) | (Fr >= F_max - tol))),
                  "voltage": float(np.mean(np.abs(U) >= U_lim - 0.1)),
                  "track_rms": float(np.sqrt(np.mean((Fr - Fa) ** 2))),
                  "ref_std": float(np.std(Fr))}
    return out


def run_cases(cases=CASES) -> list:
    """[(case, :func:`em_limits` of it)] for each case (label, road class, speed, overrides)."""
    return [((label, cls, v, ov), em_limits(cls, v, ov)) for label, cls, v, ov in cases]


def table(results=None) -> str:
    """The Markdown table of docs/ride-control.md, section 4 (the range over the corners of each share),
    from :func:`run_cases` (run now if not given)."""
    lines = ["| case | class | km/h | seat Wk EM / passive | F_ref at its bound | winding voltage at its limit "
             "| RMS F_ref - F_act [N] |", "|---|---|---|---|---|---|---|"]
    for (label, cls, v, _), r in (run_cases() if results is None else results):
        b, u, e = ((min(r[c][k] for c in CORNERS), max(r[c][k] for c in CORNERS))
                   for k in ("bound", "voltage", "track_rms"))
        lines.append(f"| {label} | {cls} | {v:g} | {r['seat_wk_ratio']:.3f} | {100 * b[0]:.0f}-{100 * b[1]:.0f} % "
                     f"| {100 * u[0]:.0f}-{100 * u[1]:.0f} % | {e[0]:.0f}-{e[1]:.0f} |")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    print(table())
