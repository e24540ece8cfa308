"""The energy audit of an actuator's bus energy, and the motor-constant sensitivity built on it
(docs/full-vehicle.md, "Energy audit", "The EM baseline's motor constant").

Every actuator FMU (VgaActuator, EmActuator) integrates its own loss and work
terms inside its steps (:meth:`vga_fmu.actuator.Actuator.energies`,
:meth:`vga_fmu.vehicle.em_actuator.EmActuator.energies`); over a window
[t0, t1] the bus energy must equal

    E_bus = E_cu + E_fric + E_drive + E_dump + W_mech + dE_kin + dE_mag + dE_spring   (A1)

copper, friction (VGA), drive (converter) losses, the energy a non-regenerative
drive dissipates, the mechanical work given to the suspension (negative: taken
from it, the energy a regenerative drive can return), and the changes of the
arm's kinetic, the winding's magnetic and the VGA spring's potential energy.
The terms are independent integrals (the drive's exact copper integral, the
friction moment times the speed, F_act along the wishbone's travel), so the
residual of (A1) checks the audit; ``closure`` is |residual| divided by the
gross flow (the sum of the terms' magnitudes), which stays meaningful where
E_bus is near zero.
"""

from __future__ import annotations

import numpy as np

#: (key in the split, the actuator output it is the change of), in the order of (A1)
TERMS = (("copper", "E_cu"), ("friction", "E_fric"), ("drive", "E_drive"), ("dumped", "E_dump"),
         ("mechanical", "W_mech"), ("kinetic", "E_kin"), ("magnetic", "E_mag"), ("spring", "E_spring"))
#: the output the split accounts for
BUS = "E_bus"


def term_variables(component: str, has) -> list[str]:
    """The recorded names ``component.E_*`` of the terms that component has (``has(name)`` tells)."""
    return [f"{component}.{v}" for _, v in TERMS if has(f"{component}.{v}")]


def split(data, components, sel=None) -> dict:
    """The terms of (A1) [J], summed over ``components``, over the samples ``sel`` of ``data``.

    Parameters
    ----------
    data : numpy structured array
        The recorded results (``component.E_bus`` and the terms' outputs).
    components : list of str
        Actuator instance names (e.g. the four VGAs of a car).
    sel : boolean array or None
        The window's samples (their first and last are used); None: the whole record.

    Returns ``{"bus": ..., <term>: ..., "residual": bus - sum of terms, "closure": |residual| / gross
    flow}``; terms a component does not have are absent (or 0 when another component has them).
    """
    names = set(data.dtype.names)
    idx = np.flatnonzero(sel) if sel is not None else np.arange(len(data))
    i0, i1 = int(idx[0]), int(idx[-1])
    out = {"bus": 0.0}
    for c in components:
        out["bus"] += float(data[f"{c}.{BUS}"][i1] - data[f"{c}.{BUS}"][i0])
        for key, var in TERMS:
            ref = f"{c}.{var}"
            if ref in names:
                out[key] = out.get(key, 0.0) + float(data[ref][i1] - data[ref][i0])
    terms = [out[k] for k, _ in TERMS if k in out]
    out["residual"] = out["bus"] - float(np.sum(terms))
    gross = float(np.sum(np.abs(terms)))
    out["closure"] = abs(out["residual"]) / gross if gross > 0.0 else 0.0
    return out


def plot_splits(ax, splits: dict) -> None:
    """Stacked bars of the terms of (A1), one bar per split (``label -> split``): positive terms up,
    negative ones down, the bus energy as a black marker with its value and the residual in J. The
    legend lists the terms that can be seen (at least 1 % of the largest bar); the others are named
    under the axes with their largest magnitude."""
    from .plotstyle import number_text

    labels = list(splits)
    x = np.arange(len(labels))
    up, down = np.zeros(len(labels)), np.zeros(len(labels))
    span = max([1e-300] + [abs(splits[lb].get("bus", 0.0)) for lb in labels]
               + [sum(abs(splits[lb].get(k, 0.0)) for k, _ in TERMS) for lb in labels])
    hidden = []
    for j, (key, _) in enumerate(TERMS):
        vals = np.array([splits[lb].get(key, 0.0) for lb in labels])
        if not np.any(vals):
            continue
        seen = float(np.max(np.abs(vals))) >= 0.01 * span
        if not seen:
            hidden.append(f"{key} {float(np.max(np.abs(vals))):.2g} J")
        pos, neg = np.maximum(vals, 0.0), np.minimum(vals, 0.0)
        ax.bar(x, pos, bottom=up, color=f"C{j}", label=key if seen else f"_{key}", width=0.55)
        ax.bar(x, neg, bottom=down, color=f"C{j}", width=0.55)
        up += pos
        down += neg
    bus = [splits[lb]["bus"] for lb in labels]
    ax.plot(x, bus, "kD", label="bus energy")
    for xi, b, top, lb in zip(x, bus, up, labels):
        ax.annotate(f"bus {number_text(b)} J\nresidual {number_text(splits[lb]['residual'])} J", (xi, max(top, b)),
                    textcoords="offset points", xytext=(0, 4), fontsize="small", ha="center", va="bottom")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(x, labels)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo - 0.05 * (hi - lo), hi + 0.15 * (hi - lo))  # room for the labels and the lowest bar
    ax.set_ylabel("energy [J]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    if hidden:
        ax.text(1.03, 0.0, "too small to see:\n" + "\n".join(hidden), transform=ax.transAxes, fontsize="x-small",
                va="bottom", ha="left", color="0.3")
    ax.grid(True, axis="y", alpha=0.3)


# --- the motor constant K_m = K / sqrt(R) ------------------------------------------------

def copper_at(E_cu_ref: float, K_m_ref: float, K_m: float) -> float:
    """The copper loss at motor constant K_m for the same force history [J or W]: at a fixed force
    constant K the current is the same and R = (K / K_m)^2, so E_cu scales as (K_m_ref / K_m)^2."""
    return E_cu_ref * (K_m_ref / K_m) ** 2


def bus_at(split_ref: dict, K_m_ref: float, K_m: float) -> float:
    """The bus energy (or power) of a split at another motor constant: the copper term rescaled by
    :func:`copper_at`, every other term (drive losses, work, stored energies) unchanged (they
    depend on the current and the motion, not on R)."""
    return split_ref["bus"] - split_ref["copper"] + copper_at(split_ref["copper"], K_m_ref, K_m)


def break_even(split_ref: dict, K_m_ref: float, target: float) -> float:
    """The K_m at which :func:`bus_at` equals ``target`` (inf: never, the rest alone exceeds it;
    0: any K_m does)."""
    rest = split_ref["bus"] - split_ref["copper"]
    if split_ref["copper"] <= 0.0:
        return 0.0 if rest <= target else float("inf")
    if target <= rest:
        return float("inf")
    return K_m_ref * float(np.sqrt(split_ref["copper"] / (target - rest)))
