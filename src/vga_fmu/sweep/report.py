"""The full-car comfort and energy map (``sweeps/full_car_map.yaml``) as a Markdown table for the docs.

``python -m vga_fmu.sweep.report results/sweeps/full_car_map/sweep.csv [sweeps/full_car_map.yaml]``
prints the table of docs/full-vehicle.md ("Comfort and energy map"): per road class and speed,
the seat Wk RMS of the three cars with the ISO 2631-1 comfort reaction
(:func:`vga_fmu.vehicle.comfort.comfort_label`), roll-rate RMS, front-left travel RMS and
dynamic tyre load, and the mean power per car and per corner. The power columns are the
sweep file's power metrics (the ones it anchors as ``&vga_power``, ``&em_power``, ``&vga_FL``
..., so that renaming them there renames them here).
"""

from __future__ import annotations

from pathlib import Path

from ..files import read_csv

#: the checkout (its sweeps/ folder holds the map's sweep file)
ROOT = Path(__file__).resolve().parents[3]

CARS = (("passive", "passive"), ("VGA", "active"), ("EM", "em"))
CORNERS = ("FL", "FR", "RL", "RR")


def power_names(sweep_file) -> dict[str, str]:
    """The power metrics of a map sweep file by role: ``vga``, ``em``, ``vga_FL``, ..., ``em_RR``."""
    import yaml

    from ..files import MAX_TEXT_BYTES, read_text

    text = read_text(Path(sweep_file), MAX_TEXT_BYTES, "sweep file")
    out = {}
    for ev in yaml.parse(text):  # the anchors name the roles: &vga_power, &em_power, &vga_FL, ...
        anchor = getattr(ev, "anchor", None)
        if anchor and isinstance(ev, yaml.ScalarEvent):
            out.setdefault(anchor.replace("_power", ""), ev.value)
    return out


def _f(v, fmt):
    try:
        return format(float(v), fmt)
    except (TypeError, ValueError):
        return "-"


def map_table(csv_path, sweep_file) -> str:
    """The Markdown tables of the map (comfort, then power) from its ``sweep.csv``."""
    from ..vehicle.comfort import comfort_label

    rows = read_csv(csv_path)
    pw = power_names(sweep_file)
    lines = ["| class | km/h | " + " | ".join(f"Wk {c} [m/s2]" for c, _ in CARS)
             + " | roll rate RMS p / VGA / EM [rad/s] | travel RMS FL p / VGA / EM [mm]"
             + " | dyn. tyre load RMS FL p / VGA / EM [1] |",
             "|---|---|" + "---|" * 6]
    for r in rows:
        wk = [f"{_f(r[f'seat_wk_rms_{s}'], '.3f')} ({comfort_label(float(r[f'seat_wk_rms_{s}']))})"
              for _, s in CARS]
        rr = " / ".join(_f(r[f"roll_rate_rms_{s}"], ".4f") for _, s in CARS)
        tr = " / ".join(_f(1e3 * float(r[f"travel_rms_FL_{s}"]), ".1f") for _, s in CARS)
        ty = " / ".join(_f(r[f"tyre_load_rms_FL_{s}"], ".3f") for _, s in CARS)
        lines.append(f"| {r['road.class']} | {_f(r['road.speed_kmh'], '.0f')} | " + " | ".join(wk)
                     + f" | {rr} | {tr} | {ty} |")
    lines += ["", "| class | km/h | VGA car [W] | VGA FL / FR / RL / RR [W] | EM car [W] | EM FL / FR / RL / RR [W] |",
              "|---|---|---|---|---|---|"]
    for r in rows:
        corners = {car: " / ".join(_f(r[pw[f"{car}_{c}"]], ".1f") for c in CORNERS) for car in ("vga", "em")}
        lines.append(f"| {r['road.class']} | {_f(r['road.speed_kmh'], '.0f')} | {_f(r[pw['vga']], '.1f')} | "
                     f"{corners['vga']} | {_f(r[pw['em']], '.1f')} | {corners['em']} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # its command line: vga_fmu.cli.sweep
    from vga_fmu.cli.sweep import report_main

    raise SystemExit(report_main())
