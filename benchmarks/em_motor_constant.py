"""How the EM baseline's motor constant K_m = K_em / sqrt(R_em) moves its bus power, against the VGA
car (docs/full-vehicle.md, "The EM baseline's motor constant").

Runs (or reads, with --results) the three full-car scenarios, takes the energy audit (A1) of the
four EM actuators over each scenario's power window (the cornering hold 3-7 s, the braking hold
2.5-4.5 s, class C 2-12 s) and rescales its copper term to each K_m at a fixed force constant
(vga_fmu.energy.bus_at: same current, R = (K_em / K_m)^2, every other term unchanged),
then finds the break-even K_m where the EM car's bus power equals the VGA car's. The bus limits
the voltage (M2a): holding the largest corner's current I takes (R_em + 2 R_on + R_series) I, so
below the K_m where that exceeds U_bus the EM actuator cannot hold the corner at all (marked in
the table and the plot). The same rescaling for the VGA's own motor (K / sqrt(R) = 0.277
N.m/sqrt(W)) on class C, where its copper loss matters. docs/full-vehicle.md's table is
generated from the same runs by vga_fmu.analysis.fullcar_tables.

    python benchmarks/em_motor_constant.py                   # runs the three scenarios (minutes)
    python benchmarks/em_motor_constant.py --results results  # reads results/full_car_*/results.csv
    python benchmarks/em_motor_constant.py --results results/docs_full_vehicle   # the tables' runs

Writes results/em_motor_constant/km_table.csv and km_sensitivity.png; prints the tables.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from vga_fmu import energy
from vga_fmu.files import save_figure_atomic, write_rows_csv
from vga_fmu.parameters import default

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"cornering": ("full_car_cornering", 3.0, 7.0), "braking": ("full_car_braking", 2.5, 4.5),
             "class C": ("full_car_iso8608_C", 2.0, 12.0)}
#: the folder names of the same runs written by vga_fmu.analysis.fullcar_runs
RUN_KEYS = {"full_car_cornering": "cornering", "full_car_braking": "braking", "full_car_iso8608_C": "class_C"}
K_M = (40.0, 50.0, 75.0, 100.0, 150.0, 200.0, 300.0)
CORNERS = ("FL", "FR", "RL", "RR")


def _read(path: Path) -> np.ndarray:
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    cols = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2).T
    return np.rec.fromarrays(list(cols), names=header)


def scenario_data(name: str, results: Path | None) -> np.ndarray:
    if results is not None:
        path = results / name / "results.csv"
        return _read(path if path.is_file() else results / RUN_KEYS[name] / "results.csv")
    from vga_fmu.cosim import run_scenario

    return run_scenario(str(ROOT / "scenarios" / f"{name}.yaml"), plots=False).data


def splits(data, t0, t1) -> tuple[dict, dict]:
    t = data["time"]
    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    return (energy.split(data, [f"vga_{c}" for c in CORNERS], sel),
            energy.split(data, [f"em_{c}" for c in CORNERS], sel))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, help="folder with full_car_*/results.csv (else run them)")
    ap.add_argument("-o", "--out", type=Path, default=Path("results") / "em_motor_constant")
    a = ap.parse_args(argv)
    K_ref = default("K_em") / math.sqrt(default("R_em"))
    Kv_ref = default("K") / math.sqrt(default("R"))
    from vga_fmu.parameters import Bus

    bus = Bus()
    R_drop = 2 * bus.R_on + bus.R_series
    rows, vga, em_split, vga_split, I_hold = [], {}, {}, {}, {}
    for label, (name, t0, t1) in SCENARIOS.items():
        data = scenario_data(name, a.results)
        sv, se = splits(data, t0, t1)
        T = t1 - t0
        sel = (data["time"] >= t0 - 1e-9) & (data["time"] <= t1 + 1e-9)
        I_hold[label] = max(float(np.mean(np.abs(data[f"em_{c}.I"][sel]))) for c in CORNERS)
        vga[label] = sv["bus"] / T
        em_split[label] = {k: v / T for k, v in se.items()}
        vga_split[label] = {k: v / T for k, v in sv.items()}
    def need(lb, K):  # the voltage that holds the largest corner's mean current at K_m [V]
        return ((default("K_em") / K) ** 2 + R_drop) * I_hold[lb]

    for K in K_M:
        rows.append([K] + [energy.bus_at(em_split[lb], K_ref, K) for lb in SCENARIOS]
                    + [need(lb, K) for lb in ("cornering", "braking")])
    be = [energy.break_even(em_split[lb], K_ref, vga[lb]) for lb in SCENARIOS]
    cols = (["K_m_N_per_sqrtW"] + [f"em_bus_W_{lb.replace(' ', '_')}" for lb in SCENARIOS]
            + ["U_hold_V_cornering", "U_hold_V_braking"])
    a.out.mkdir(parents=True, exist_ok=True)
    write_rows_csv(a.out / "km_table.csv", cols, rows + [["vga_bus_W"] + [vga[lb] for lb in SCENARIOS] + ["", ""],
                                                         ["break_even_K_m"] + be + ["", ""]])
    print("| K_m [N/sqrt(W)] | " + " | ".join(f"EM {lb} [W]" for lb in SCENARIOS)
          + f" | voltage to hold the corner / the stop [V] (bus {bus.U_bus:g} V) |")
    print("|---|" + "---|" * (len(SCENARIOS) + 1))
    for r in rows:
        cells = []
        for lb, v in zip(SCENARIOS, r[1:]):
            hold = {"cornering": r[-2], "braking": r[-1]}.get(lb)
            cells.append(f"cannot hold ({hold:.1f} V)" if hold is not None and hold > bus.U_bus else f"{v:.4g}")
        print(f"| {r[0]:g} | " + " | ".join(cells) + f" | {r[-2]:.1f} / {r[-1]:.1f} |")
    print("| VGA car | " + " | ".join(f"{vga[lb]:.4g}" for lb in SCENARIOS) + " |")
    print("| break-even K_m | " + " | ".join("never" if math.isinf(b) else f"{b:.4g}" for b in be) + " |")
    print(f"\nEM copper at K_m = {K_ref:g}: " + ", ".join(f"{lb} {em_split[lb]['copper']:.4g} W" for lb in SCENARIOS))
    print("\nVGA motor, class C: K_m [N.m/sqrt(W)] -> bus power [W] (copper rescaled)")
    for f in (0.5, 0.75, 1.0, 1.5, 2.0):
        print(f"  {f * Kv_ref:.3f} ({f:g} x): {energy.bus_at(vga_split['class C'], Kv_ref, f * Kv_ref):.4g}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(SCENARIOS), figsize=(13, 3.8))
    for ax, lb, b in zip(axes, SCENARIOS, be):
        Ks = np.linspace(40.0, max(320.0, 1.15 * b if math.isfinite(b) else 0.0), 300)
        P = [energy.bus_at(em_split[lb], K_ref, K) for K in Ks]
        ax.plot(Ks, P, label="EM car")
        if lb in ("cornering", "braking"):  # below this K_m the bus cannot drive the holding current
            K_lim = default("K_em") / math.sqrt(max(bus.U_bus / I_hold[lb] - R_drop, 1e-12))
            if K_lim > Ks[0]:
                ax.axvspan(Ks[0], K_lim, color="C3", alpha=0.15, label=f"cannot hold (K_m < {K_lim:.0f})")
        if min(P) > 0 and vga[lb] > 0:
            ax.set_yscale("log")
        ax.axhline(vga[lb], color="C1", ls="--", label="VGA car")
        if not math.isinf(b):
            ax.axvline(b, color="0.5", ls=":", label=f"break-even {b:.0f}")
        ax.set_xlabel("EM motor constant K_m [N/sqrt(W)]")
        ax.set_ylabel("bus power, four actuators [W]")
        ax.set_title(lb)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle("EM baseline vs VGA: mean bus power against the EM's motor constant")
    fig.tight_layout()
    save_figure_atomic(fig, a.out / "km_sensitivity.png")
    print(f"wrote {a.out / 'km_table.csv'}, {a.out / 'km_sensitivity.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
