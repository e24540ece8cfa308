"""docs/full-vehicle.md's tables, generated from the runs that give them.

    python -m vga_fmu.analysis.fullcar_tables            # runs the shipped full-car scenarios and
                                                         # their variants (minutes), rewrites the tables
    python -m vga_fmu.analysis.fullcar_tables --check    # the same runs; exit 1 if a table differs
    ... --results DIR                                    # reuse the runs in DIR (run the missing ones)
    ... --map results/sweeps/full_car_map/sweep.csv      # also the map's tables (section 14) from its sweep

The runs are :mod:`vga_fmu.analysis.fullcar_runs` (the shipped scenarios; the worst-case
geometry; the VGA's hold flipped; non-regenerative drives; the map's class A and B roads), on
the direct backend (the same slave classes as the FMUs, equal to them to 1e-9). Each table of
the page sits between ``<!-- generated: NAME -->`` and ``<!-- /generated: NAME -->``; this
module rewrites what is between them (and nothing else) from the runs, so that a model change
cannot leave a table stale: an e2e test runs ``--check``. Numbers in the prose around a table
are the table's, or inside a generated block themselves.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from .. import energy
from .fullcar_runs import CORNERS, ROOT, ensure, hold_default

DOC = ROOT / "docs" / "full-vehicle.md"
MARK = re.compile(r"(<!-- generated: (?P<name>[a-z_]+) -->\n)(?P<body>.*?)(<!-- /generated: (?P=name) -->)",
                  re.S)
#: the scenarios' power windows [s] (their summary's from/to), for the splits and the K_m table
WINDOWS = {"cornering": (3.0, 7.0), "braking": (2.5, 4.5), "class": (2.0, 12.0)}
K_M = (40.0, 50.0, 75.0, 100.0, 150.0, 200.0, 300.0)
IDLE = (0.5, 1.0, 3.0)  # W per drive: the bracket of P_idle
R_SER = (2e-3, 5e-3, 10e-3)  # Ohm: the bracket of R_series


# --- reading the runs ------------------------------------------------------------------------

class Run:
    """One run folder: its metrics and its recorded data."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.summary = json.loads((self.folder / "summary.json").read_text())
        self.m = self.summary["metrics"]
        path = self.folder / "results.csv"
        with open(path) as f:
            header = f.readline().strip().split(",")
        cols = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2).T
        self.data = np.rec.fromarrays(list(cols), names=header)

    def __getitem__(self, k):
        return self.m[k]

    def sel(self, t0=None, t1=None):
        t = self.data["time"]
        s = np.ones(len(t), bool)
        if t0 is not None:
            s &= t >= t0 - 1e-9
        if t1 is not None:
            s &= t <= t1 + 1e-9
        return s

    def split(self, kind: str, t0=None, t1=None) -> dict:
        """(A1) over the window, four actuators of ``kind`` (vga, em), with the VGA's mechanical and
        spring terms as their dynamic parts (:func:`dynamic_split`)."""
        s = self.sel(t0, t1)
        sp = energy.split(self.data, [f"{kind}_{c}" for c in CORNERS], s)
        return dynamic_split(sp, self.data, s) if kind == "vga" else sp

    def I_bus_peak(self, kind: str, U_bus: float) -> tuple[float, float]:
        """(largest step mean of P_bus of one actuator [W], that over U_bus [A])."""
        P = max(float(np.max(np.abs(self.data[f"{kind}_{c}.P_bus"]))) for c in CORNERS)
        return P, P / U_bus

    def hold_current(self, t0, t1) -> float:
        """The largest of the four EM actuators' mean |I| over the window [A]."""
        s = self.sel(t0, t1)
        return max(float(np.mean(np.abs(self.data[f"em_{c}.I"][s]))) for c in CORNERS)


def dynamic_split(sp: dict, data, sel) -> dict:
    """The VGA's split with the static load's share taken out of W_mech and E_spring.

    F_act = F_nom + dF: W_mech = F_nom ds + the work of dF, and the spring term of (3) holds the
    same F_nom ds with the other sign (the static load is carried by the spring through the arm).
    Both report the dynamic part, W_mech - F_nom sum(ds_i) and dE_spring + F_nom sum(ds_i) (ds_i
    the net travel of corner i over the window, MR = 1), like for like with the EM actuator's
    K_em I v; the total and the residual of (A1) are unchanged.
    """
    from ..parameters import default

    idx = np.flatnonzero(sel)
    i0, i1 = int(idx[0]), int(idx[-1])
    ds = sum(float(data[f"car.travel_{c}"][i1] - data[f"car.travel_{c}"][i0]) for c in CORNERS)
    static = default("m_l") * default("g") * ds
    out = dict(sp)
    out["static"] = static
    out["mechanical"] = sp["mechanical"] - static
    out["spring"] = sp["spring"] + static
    return out


# --- formatting ------------------------------------------------------------------------------

def g(v: float, n: int = 3) -> str:
    """v to n significant digits, no exponent for |v| >= 1e-3."""
    if v == 0 or not math.isfinite(v):
        return f"{v:g}"
    if abs(v) < 1e-3:
        return f"{v:.0e}"
    d = max(n - 1 - int(math.floor(math.log10(abs(v)))), 0)
    s = f"{v:.{d}f}"
    return "0" if float(s) == 0.0 else s


def f(v: float, d: int = 1) -> str:
    s = f"{v:.{d}f}"
    return s.replace("-", "") if float(s) == 0.0 else s


def pct(new: float, ref: float, d: int = 1) -> str:
    return f"{100.0 * (new - ref) / abs(ref):+.{d}f} %"


def table(header, rows) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


# --- the tables ------------------------------------------------------------------------------

def t_cornering(R) -> str:
    c, fl, hold = R["cornering"], R["cornering_flip"], hold_default()
    on, off = (c, fl) if hold else (fl, c)
    return table(["", "passive", "VGA", "EM"], [
        ["steady roll [rad] (`roll_steady_passive`, `roll_steady_active`, `roll_steady_em`)",
         f"{g(c['roll_steady_passive'])} ({f(math.degrees(c['roll_steady_passive']), 2)} deg)",
         f"{g(c['roll_steady_active'])} ({f(math.degrees(c['roll_steady_active']), 2)} deg)", g(c["roll_steady_em"])],
        ["peak roll [rad]", g(c["roll_peak_passive"]), g(c["roll_peak_active"], 2), g(c["roll_peak_em"], 2)],
        ["steady front-left travel [mm]", f(1e3 * c["travel_steady_passive_FL"]),
         g(1e3 * c["travel_steady_active_FL"], 2), ""],
        ["mean bus power over the hold, four actuators [W] (`vga_bus_power_mean`, `em_bus_power_mean`)", "-",
         f"**{g(c['vga_bus_power_mean'])}**", f"**{g(c['em_bus_power_mean'])}**"],
        ["mean terminal power over the hold [W] (`vga_power_mean`, `em_power_mean`)", "-",
         g(c["vga_power_mean"]), g(c["em_power_mean"])],
        ["bus / terminal energy over the manoeuvre [J] (`vga_bus_energy` / `vga_energy`, `em_*`)", "-",
         f"{g(c['vga_bus_energy'])} / {g(c['vga_energy'])}", f"{g(c['em_bus_energy'])} / {g(c['em_energy'])}"],
        [f"the same with the VGA's hold {'off' if hold else 'on'} (section 11): bus / terminal power [W]", "-",
         f"{g(fl['vga_bus_power_mean'])} / {g(fl['vga_power_mean'])}", ""],
    ]) + ("\n" + f"The hold is {'on' if hold else 'off'} as shipped (section 11): "
          f"{g(on['vga_bus_power_mean'])} W at the bus with it, {g(off['vga_bus_power_mean'])} W without.\n")


def t_cornering_text(R) -> str:
    c, fl, hold = R["cornering"], R["cornering_flip"], hold_default()
    on, off = (c, fl) if hold else (fl, c)
    I = c.hold_current(*WINDOWS["cornering"])
    return (f"**The EM actuator pays for holding it**: up to {f(I, 1)} A per corner, "
            f"{g(min(c[f'em_power_{x}'] for x in CORNERS))}-{g(max(c[f'em_power_{x}'] for x in CORNERS))} W per "
            f"corner at the terminals, {g(c['em_power_mean'])} W for the car, for as long as the corner lasts. "
            f"Over the hold the EM car takes {g(c['em_bus_power_mean'] / on['vga_bus_power_mean'], 2)} times the "
            f"VGA car's bus power with the VGA's hold on ({g(c['em_bus_power_mean'] / off['vga_bus_power_mean'], 2)} "
            f"times with it off), over the whole manoeuvre {g(c['em_bus_energy'] / c['vga_bus_energy'], 2)} times its "
            f"bus energy.\n")


def t_braking(R) -> str:
    b, fl, hold = R["braking"], R["braking_flip"], hold_default()
    return table(["", "passive", "VGA", "EM"], [
        ["steady pitch, nose down [rad] (`pitch_steady_*`)",
         f"{g(b['pitch_steady_passive'])} ({f(math.degrees(b['pitch_steady_passive']), 2)} deg)",
         f"{g(b['pitch_steady_active'])} ({f(math.degrees(b['pitch_steady_active']), 2)} deg)", g(b["pitch_steady_em"])],
        ["peak pitch [rad]", g(b["pitch_peak_passive"]), g(b["pitch_peak_active"], 2), g(b["pitch_peak_em"], 2)],
        ["pitch rebound after the stop [rad]", g(b["pitch_rebound_passive"]), g(b["pitch_rebound_active"], 1), ""],
        ["mean bus power over the hold, four actuators [W] (`*_bus_power_mean`)", "-",
         f"**{g(b['vga_bus_power_mean'])}**", f"**{g(b['em_bus_power_mean'])}**"],
        ["mean terminal power over the hold [W] (`*_power_mean`)", "-", g(b["vga_power_mean"]), g(b["em_power_mean"])],
        ["bus / terminal energy over the manoeuvre [J]", "-", f"{g(b['vga_bus_energy'])} / {g(b['vga_energy'])}",
         f"{g(b['em_bus_energy'])} / {g(b['em_energy'])}"],
        [f"the same with the VGA's hold {'off' if hold else 'on'}: bus / terminal power [W]", "-",
         f"{g(fl['vga_bus_power_mean'])} / {g(fl['vga_power_mean'])}", ""],
    ])


def t_geometry(R) -> str:
    rows = []
    for label, key, ang, unit in (("cornering 0.5 g", "cornering", "roll", "roll"),
                                  ("braking 0.6 g", "braking", "pitch", "pitch")):
        gr, sh = R[f"{key}_ground"], R[key]
        rows += [
            [f"{label}: passive steady / peak {unit} [rad]",
             f"{g(gr[f'{ang}_steady_passive'])} / {g(gr[f'{ang}_peak_passive'])}",
             f"{g(sh[f'{ang}_steady_passive'])} / {g(sh[f'{ang}_peak_passive'])}"],
            [f"{key}: VGA and EM steady {unit} [rad]", f"{g(gr[f'{ang}_steady_active'])} / {g(gr[f'{ang}_steady_em'])}",
             f"{g(sh[f'{ang}_steady_active'])} / {g(sh[f'{ang}_steady_em'])}"],
            [f"{key}: hold power at the 48 V bus VGA / EM, four actuators [W]",
             f"{g(gr['vga_bus_power_mean'])} / {g(gr['em_bus_power_mean'])}",
             f"{g(sh['vga_bus_power_mean'])} / {g(sh['em_bus_power_mean'])}"],
            [f"{key}: hold power at the terminals VGA / EM [W]",
             f"{g(gr['vga_power_mean'])} / {g(gr['em_power_mean'])}", f"{g(sh['vga_power_mean'])} / {g(sh['em_power_mean'])}"],
            [f"{key}: EM per front corner at the terminals [W]", g(gr["em_power_FR"]), g(sh["em_power_FR"])],
            [f"{key}: terminal energy over the manoeuvre VGA / EM [J]", f"{g(gr['vga_energy'])} / {g(gr['em_energy'])}",
             f"{g(sh['vga_energy'])} / {g(sh['em_energy'])}"],
        ]
    return table(["", "ground centres", "saloon centres (defaults)"], rows)


def t_class_c(R) -> str:
    c, n = R["class_C"], R["class_C_nonregen"]
    P = lambda k: ", ".join(f(c[f"{k}_power_{x}"]) for x in CORNERS)  # noqa: E731
    rows = [
        ["seat acceleration, Wk-weighted RMS [m/s2] (`seat_wk_rms_*`)"] + [g(c[f"seat_wk_rms_{k}"]) for k in ("passive", "active", "em")],
        ["seat acceleration RMS [m/s2]"] + [g(c[f"seat_acc_rms_{k}"]) for k in ("passive", "active", "em")],
        ["roll rate RMS [rad/s]"] + [g(c[f"roll_rate_rms_{k}"]) for k in ("passive", "active", "em")],
        ["pitch rate RMS [rad/s]"] + [g(c[f"pitch_rate_rms_{k}"]) for k in ("passive", "active", "em")],
        ["travel RMS FL / RR [mm]"] + [f"{f(1e3 * c[f'travel_rms_FL_{k}'])} / {f(1e3 * c[f'travel_rms_RR_{k}'])}"
                                       for k in ("passive", "active", "em")],
        ["travel peak FL [mm]"] + [f(1e3 * c[f"travel_peak_FL_{k}"]) for k in ("passive", "active", "em")],
        ["dynamic tyre load RMS / static, FL / RR"] + [f"{f(c[f'tyre_load_rms_FL_{k}'], 3)} / {f(c[f'tyre_load_rms_RR_{k}'], 3)}"
                                                       for k in ("passive", "active", "em")],
        ["mean terminal power FL, FR, RL, RR [W]", "-", P("vga"), P("em")],
        ["mean terminal power, four actuators [W] (`vga_power_mean`, `em_power_mean`)", "-",
         f(c["vga_power_mean"]), f(c["em_power_mean"])],
        ["mean bus power, four actuators [W] (`vga_bus_power_mean`, `em_bus_power_mean`), regenerative drives", "-",
         f"**{f(c['vga_bus_power_mean'])}**", f"**{f(c['em_bus_power_mean'])}**"],
        ["the same with non-regenerative drives (`regenerative` false for the eight)", "-",
         f"**{f(n['vga_bus_power_mean'])}**", f"**{f(n['em_bus_power_mean'])}**"],
    ]
    return table(["", "passive", "VGA", "EM"], rows)


def t_class_c_text(R) -> str:
    c = R["class_C"]
    sv, se = R["class_C"].split("vga", *WINDOWS["class"]), R["class_C"].split("em", *WINDOWS["class"])
    T = WINDOWS["class"][1] - WINDOWS["class"][0]
    n = R["class_C_nonregen"]
    return (
        f"The energy audit (section 10: independent integrals that account for the bus energy to "
        f"{sv['closure']:.0e}) says where the VGA car's {f(c['vga_bus_power_mean'])} W at the bus go, per second "
        f"of the {T:g} s window: **{f(sv['friction'] / T)} W friction** in motor and reductor, "
        f"**{f(sv['copper'] / T)} W copper** in the winding, {f(sv['drive'] / T)} W in the drives, "
        f"{f(sv['spring'] / T, 2)} W into the springs and {f(sv['kinetic'] / T, 2)} W into the arms' inertia (both "
        f"stored, not lost: the window ends elsewhere than it starts), and **{f(sv['mechanical'] / T)} W of "
        f"mechanical work** (the dynamic work, without the static load's share; section 10): the skyhook "
        f"forces mostly work against the suspension motion, so the suspension drives the actuators, and that "
        f"power comes back to the bus. The EM car's {f(c['em_bus_power_mean'])} W at the bus are "
        f"{f(se['copper'] / T)} W copper and {f(se['drive'] / T)} W drive losses against "
        f"{f(-se['mechanical'] / T)} W of mechanical power taken from the suspension and returned: the direct "
        f"drive, with no gear and no friction, recovers what the VGA's friction turns into heat. With "
        f"non-regenerative drives (nothing returned to the bus, section 9) the VGA car costs "
        f"{f(n['vga_bus_power_mean'])} W and the EM car {f(n['em_bus_power_mean'])} W. Why the ride scenario "
        f"gives the EM actuators a winding for the 48 V bus (K_em 50 N/A, R_em 0.25 Ohm; the same motor "
        f"constant): with the default 100 V winding (K_em 100 N/A, R_em 1 Ohm) the bus limits the drive and "
        f"the EM car's seat Wk RMS would be {g(R['class_C_em100V']['seat_wk_rms_em'])} m/s2 instead of "
        f"{g(c['seat_wk_rms_em'])} (the passive car's {g(c['seat_wk_rms_passive'])}), its bus power "
        f"{f(R['class_C_em100V']['em_bus_power_mean'])} W.\n")


def t_bump(R) -> str:
    b = R["bump"]
    return table(["", "passive", "VGA", "EM"], [
        ["peak roll [rad]"] + [g(b[f"roll_peak_{k}"], 2) for k in ("passive", "active", "em")],
        ["peak roll rate [rad/s]"] + [g(b[f"roll_rate_peak_{k}"]) for k in ("passive", "active", "em")],
        ["peak seat acceleration [m/s2]", g(b["seat_acc_peak_passive"]), g(b["seat_acc_peak_active"]),
         f"**{g(b['seat_acc_peak_em'])}**"],
        ["peak dynamic tyre load FL / static"] + [g(b[f"tyre_load_peak_FL_{k}"]) for k in ("passive", "active", "em")],
        ["terminal energy over the 3 s [J]", "-", g(b["vga_energy"]),
         f"{g(b['em_energy'])}" + (" (regenerated)" if b["em_energy"] < 0 else "")],
    ])


def _bus():
    from ..parameters import Bus

    return Bus()


def t_bus(R) -> str:
    """Bus-current peaks, what the drives add, and the brackets of P_idle and R_series."""
    p = _bus()
    rows = []
    for label, key in (("0.5 g corner", "cornering"), ("0.6 g stop", "braking"), ("class C, 80 km/h", "class_C")):
        r = R[key]
        Pv, Iv = r.I_bus_peak("vga", p.U_bus)
        Pe, Ie = r.I_bus_peak("em", p.U_bus)
        rows.append([label, f"{g(Pv)} W, {f(Iv)} A", f"{g(Pe)} W, {f(Ie)} A",
                     f"{f(r['vga_bus_power_mean'] - r['vga_power_mean'])} / {f(r['em_bus_power_mean'] - r['em_power_mean'])}"])
    peaks = table(["run", "VGA: largest step mean of P_bus, one drive (I_bus)", "EM: the same",
                   "the drives' losses, four (bus - terminal power over the window) VGA / EM [W]"], rows)
    # brackets: the idle loss is a constant per drive, the series loss (R_series) I^2 with the same
    # current (the copper integral E_cu / R of each actuator): exact shifts of the run's bus power
    from ..parameters import default

    R_vga, R_em = default("R"), default("R_em")
    brows = []
    for label, key, win in (("0.5 g corner", "cornering", WINDOWS["cornering"]),
                            ("class C, 80 km/h", "class_C", WINDOWS["class"])):
        r = R[key]
        T = win[1] - win[0]
        sv, se = r.split("vga", *win), r.split("em", *win)
        I2 = {"vga": sv["copper"] / R_vga / T, "em": se["copper"] / R_em / T}  # sum of mean I^2 [A2]
        base = {"vga": r["vga_bus_power_mean"], "em": r["em_bus_power_mean"]}
        for kind in ("vga", "em"):
            cells = [f(base[kind] + 4 * (P - p.P_idle)) for P in IDLE]
            cells += [f(base[kind] + (Rs - p.R_series) * I2[kind]) for Rs in R_SER]
            brows.append([f"{label}, {'VGA' if kind == 'vga' else 'EM'} car"] + cells)
    brackets = table(["bus power, four actuators [W]"] + [f"P_idle {P:g} W" for P in IDLE]
                     + [f"R_series {1e3 * Rs:g} mOhm" for Rs in R_SER], brows)
    return peaks + "\n" + brackets


def t_audit(R) -> str:
    rows = []
    cols = ("bus", "copper", "friction", "drive", "mechanical", "kinetic", "magnetic", "spring", "residual")
    for label, key, win in (("cornering", "cornering", (None, None)), ("braking", "braking", (None, None)),
                            ("class C", "class_C", WINDOWS["class"])):
        for kind in ("vga", "em"):
            sp = R[key].split(kind, *win)
            cells = []
            for k in cols:
                if k not in sp:
                    cells.append("-")
                elif k in ("kinetic", "magnetic", "spring", "residual"):
                    cells.append(f"{sp[k]:.4f}" if abs(sp[k]) < 1 else f"{sp[k]:.2f}")
                else:
                    cells.append(f"{sp[k]:.1f}")
            rows.append([f"{'VGA' if kind == 'vga' else 'EM'}, {label}"] + cells + [f"{sp['closure']:.1e}"]
                        + [f"{sp['static']:.2f}" if "static" in sp else "-"])
    return table(["", *cols, "closure", "static load x net travel (taken out of mechanical and spring)"], rows)


def hold_rows(R):
    """(label, Wk off, Wk on, bus off, bus on) for the corner, the stop and the map's roads at 80 km/h."""
    hold = hold_default()
    out = []
    for label, key in (("0.5 g corner, 3-7 s", "cornering"), ("0.6 g stop, 2.5-4.5 s", "braking"),
                       ("class A, 80 km/h", "class_A"), ("class B, 80 km/h", "class_B"),
                       ("class C, 80 km/h", "class_C")):
        d, fl = R[key], R[f"{key}_flip"]
        on, off = (d, fl) if hold else (fl, d)
        out.append((label, key, off, on))
    return out


def hold_cost(R) -> float:
    """The largest relative increase [1] of seat Wk RMS and of bus power the hold causes on the roads."""
    worst = 0.0
    for _, key, off, on in hold_rows(R):
        if key.startswith("class"):
            for m in ("seat_wk_rms_active", "vga_bus_power_mean"):
                worst = max(worst, (on[m] - off[m]) / abs(off[m]))
    return worst


def t_hold(R) -> str:
    rows = []
    for label, key, off, on in hold_rows(R):
        if key in ("cornering", "braking"):
            ang = "roll" if key == "cornering" else "pitch"
            rows.append([label, f"{g(off['vga_power_mean'])} / {g(off['vga_bus_power_mean'])}",
                         f"**{g(on['vga_power_mean'], 2)} / {g(on['vga_bus_power_mean'])}**",
                         f"steady {ang} {g(off[f'{ang}_steady_active'], 4)} -> {g(on[f'{ang}_steady_active'], 4)} rad "
                         f"({pct(on[f'{ang}_steady_active'], off[f'{ang}_steady_active'])}); bus energy over the "
                         f"manoeuvre {g(off['vga_bus_energy'])} -> {g(on['vga_bus_energy'])} J"])
        else:
            rows.append([label, f"{f(off['vga_power_mean'], 2)} / {f(off['vga_bus_power_mean'], 2)}",
                         f"{f(on['vga_power_mean'], 2)} / {f(on['vga_bus_power_mean'], 2)} "
                         f"({pct(on['vga_bus_power_mean'], off['vga_bus_power_mean'], 2)})",
                         f"seat Wk {g(off['seat_wk_rms_active'], 6)} -> {g(on['seat_wk_rms_active'], 6)} m/s2 "
                         f"({pct(on['seat_wk_rms_active'], off['seat_wk_rms_active'], 4)})"])
    worst = hold_cost(R)
    verdict = (f"On the map's roads the hold costs at most {100 * worst:.2f} % of the VGA car's seat Wk RMS or bus "
               f"power (the largest of the two over classes A, B and C at 80 km/h), within the 1 % this "
               f"project allows for a default, so the hold is **{'on' if hold_default() else 'off'} by default**.\n"
               if worst <= 0.01 else
               f"On the map's roads the hold costs up to {100 * worst:.2f} % of the VGA car's seat Wk RMS or bus "
               f"power, more than the 1 % this project allows for a default, so the hold is "
               f"**{'on' if hold_default() else 'off'} by default**"
               + (" (the generator refuses this: switch the default off).\n" if hold_default() else ".\n"))
    return table(["", "hold off: terminal / bus power, four VGAs [W]", "hold on: terminal / bus power [W]",
                  "what else moves"], rows) + "\n" + verdict


def t_km(R) -> str:
    """The EM's motor constant: bus power at K_m, and whether the bus can hold the corner at all."""
    from ..parameters import default

    p = _bus()
    K_em, R_em = default("K_em"), default("R_em")
    K_ref = K_em / math.sqrt(R_em)
    R_drop = 2 * p.R_on + p.R_series
    cases = (("0.5 g corner", "cornering", WINDOWS["cornering"]), ("0.6 g stop", "braking", WINDOWS["braking"]),
             ("class C", "class_C", WINDOWS["class"]))
    em, vga, vga_fl = {}, {}, {}
    for label, key, (t0, t1) in cases:
        T = t1 - t0
        em[label] = {k: v / T for k, v in R[key].split("em", t0, t1).items()}
        vga[label] = R[key]["vga_bus_power_mean"]
        vga_fl[label] = R[f"{key}_flip"]["vga_bus_power_mean"]
    I_hold = {"corner": R["cornering"].hold_current(*WINDOWS["cornering"]),
              "corner, ground": R["cornering_ground"].hold_current(*WINDOWS["cornering"]),
              "stop": R["braking"].hold_current(*WINDOWS["braking"])}

    def need(I, K):  # the voltage that holds I at K_m (at rest: (R_em' + drop) I) [V]
        return ((K_em / K) ** 2 + R_drop) * I

    rows = []
    for K in K_M:
        cells = [f"{K:g}" + (" (default)" if abs(K - K_ref) < 1e-9 else "")]
        for label, _, _ in cases:
            v = energy.bus_at(em[label], K_ref, K)
            hold_key = {"0.5 g corner": "corner", "0.6 g stop": "stop"}.get(label)
            if hold_key and need(I_hold[hold_key], K) > p.U_bus:
                cells.append(f"cannot hold ({f(need(I_hold[hold_key], K))} V)")
            else:
                cells.append(g(v))
        U_g = need(I_hold["corner, ground"], K)
        cells.append(f"{f(need(I_hold['corner'], K))} / " + (f"**{f(U_g)}**" if U_g > p.U_bus else f(U_g)))
        rows.append(cells)
    hold = hold_default()
    be = [energy.break_even(em[lb], K_ref, vga[lb]) for lb, _, _ in cases]
    be_fl = [energy.break_even(em[lb], K_ref, vga_fl[lb]) for lb, _, _ in cases]
    fmt = lambda b: "never" if math.isinf(b) else f"**{b:.0f}**"  # noqa: E731
    lab = "on" if hold else "off"
    rows.append([f"VGA car (hold {lab}, shipped)"] + [g(vga[lb]) for lb, _, _ in cases] + [""])
    rows.append(["break-even K_m (EM = VGA)"] + [fmt(b) for b in be] + [""])
    rows.append([f"VGA car with the hold {'off' if hold else 'on'}"] + [g(vga_fl[lb]) for lb, _, _ in cases] + [""])
    rows.append([f"break-even K_m with the hold {'off' if hold else 'on'}"] + [fmt(b) for b in be_fl] + [""])
    head = ["K_m [N/sqrt(W)]", "0.5 g corner [W]", "0.6 g brake [W]", "class C [W]",
            f"voltage that holds the corner [V], saloon / ground centres (bus {p.U_bus:g} V)"]
    note = (f"(Holding currents, the largest corner's mean |I| over the hold: {f(I_hold['corner'], 2)} A in the corner, "
            f"{f(I_hold['corner, ground'], 2)} A with the centres at the ground, {f(I_hold['stop'], 2)} A in the "
            f"stop; the voltage that holds it is (R_em + 2 R_on + R_series) I with R_em = (K_em / K_m)^2, "
            f"K_em = {K_em:g} N/A; above the bus's {p.U_bus:g} V the current loop saturates (M2a) and the force "
            f"falls short. On class C the loop saturates at times at any K_m, from the back EMF K_em v, so "
            f"that column rescales a run in which it does.)\n")
    k50, k100 = R["cornering_ground_km50"], R["cornering_ground"]
    direct = (f"A direct run says the same: at K_m = 50 N/sqrt(W) (`em_*.R_em=4`) with the centres at the ground "
              f"the EM car's steady roll is {g(k50['roll_steady_em'])} rad against {g(k100['roll_steady_em'])} rad at "
              f"K_m = 100 (the VGA car's {g(k100['roll_steady_active'])}): its largest holding current is "
              f"{f(k50.hold_current(*WINDOWS['cornering']), 2)} A, the most the bus drives through "
              f"{(K_em / 50.0) ** 2 + R_drop:.3f} Ohm, where the corner needs "
              f"{f(I_hold['corner, ground'], 2)} A; the bus power over the hold is {g(k50['em_bus_power_mean'])} W.\n")
    Kv = default("K") / math.sqrt(default("R"))
    sv = {k: v / (WINDOWS["class"][1] - WINDOWS["class"][0]) for k, v in R["class_C"].split("vga", *WINDOWS["class"]).items()}
    vgam = (f"The VGA's own motor on class C (K / sqrt(R) = {Kv:.3f} N.m/sqrt(W); its copper loss "
            f"{f(sv['copper'])} W of the car's {f(sv['bus'])} W at the bus), rescaled alike: "
            + ", ".join(f"{x:g} x K_m {f(energy.bus_at(sv, Kv, x * Kv))} W" for x in (0.5, 0.75, 1.5, 2.0)) + ".\n")
    return table(head, rows) + "\n" + note + "\n" + direct + "\n" + vgam


TABLES = {"cornering": t_cornering, "cornering_text": t_cornering_text, "braking": t_braking, "geometry": t_geometry, "class_c": t_class_c,
          "class_c_text": t_class_c_text, "bump": t_bump, "bus": t_bus, "audit": t_audit, "hold": t_hold,
          "km": t_km}


#: blocks filled from a sweep's results when given (``--map``), else left as they are
OPTIONAL = ("map", "map_text")


def t_map_text(csv_path) -> str:
    """What the map says, in numbers of its sweep.csv."""
    from ..files import read_csv
    from ..sweep.report import power_names

    rows = read_csv(csv_path)
    pw = power_names(MAP_SWEEP)
    num = lambda r, k: float(r[k])  # noqa: E731
    speeds = sorted({num(r, "road.speed_kmh") for r in rows})
    out = []
    for car, key in (("VGA", "active"), ("EM", "em")):
        parts = []
        for v in speeds:
            d = [100 * (num(r, f"seat_wk_rms_{key}") / num(r, "seat_wk_rms_passive") - 1) for r in rows
                 if num(r, "road.speed_kmh") == v]
            parts.append(f"{min(d):+.1f} to {max(d):+.1f} % at {v:g} km/h")
        out.append(f"the {car} car's seat Wk RMS against the passive car's: " + ", ".join(parts))
    tr = [100 * (num(r, "travel_rms_FL_active") / num(r, "travel_rms_FL_passive") - 1) for r in rows]
    vga = [num(r, pw["vga"]) for r in rows]
    em = [num(r, pw["em"]) for r in rows]
    lo = min(rows, key=lambda r: num(r, pw["vga"]))
    hi = max(rows, key=lambda r: num(r, pw["vga"]))
    idle = 4 * _bus().P_idle
    return ("* " + ";\n  ".join(out) + f". The VGA car's front travel RMS: {min(tr):+.1f} to {max(tr):+.1f} %.\n"
            f"* **Power grows with the road.** The VGA car's bus power goes from {min(vga):.1f} W (class "
            f"{lo['road.class']}, {num(lo, 'road.speed_kmh'):g} km/h) to {max(vga):.1f} W (class {hi['road.class']}, "
            f"{num(hi, 'road.speed_kmh'):g} km/h); of the least, {idle:g} W are the four drives' idle loss. The EM car "
            f"ranges from {max(em):+.1f} W to {min(em):+.1f} W (negative: returned to the bus; section 9: with "
            f"non-regenerative drives it would draw instead). On rough roads the VGA's power is its reductor's "
            f"friction at the arm's reversals (section 10).\n")
MAP_SWEEP = ROOT / "sweeps" / "full_car_map.yaml"


def generate(R, map_csv=None) -> dict:
    out = {name: fn(R) for name, fn in TABLES.items()}
    if map_csv is not None:
        from ..sweep.report import map_table

        out["map"] = map_table(map_csv, MAP_SWEEP)
        out["map_text"] = t_map_text(map_csv)
    return out


def rewrite(text: str, tables: dict) -> tuple[str, list]:
    """``text`` with each generated block replaced; (new text, names of the blocks found)."""
    found = []

    def sub(m):
        name = m.group("name")
        if name not in tables:
            return m.group(0)
        found.append(name)
        return m.group(1) + tables[name] + m.group(4)

    return MARK.sub(sub, text), found


def load(results: Path, fresh: bool = False, log=print) -> dict:
    return {k: Run(d) for k, d in ensure(results, fresh=fresh, log=log).items()}


if __name__ == "__main__":  # its command line: vga_fmu.cli.fullcar
    from vga_fmu.cli.fullcar import tables_main

    raise SystemExit(tables_main())
