"""The runs behind docs/full-vehicle.md's tables: the shipped full-car scenarios and their variants.

Each run is a shipped scenario with overrides (the master's ``--set`` syntax), written to
``<results>/<key>/`` (``results.csv``, ``summary.json``; no plots). The VGA's hold is set
explicitly on every run that flips it, so that a run with the default hold is the shipped
scenario itself (``vga-fmu run`` gives the same numbers). The road runs use the map's point
function (:func:`vga_fmu.sweep.points.road_scenario`): the class C scenario at another road class.
:mod:`vga_fmu.analysis.fullcar_tables` turns them into the tables.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "scenarios"
CORNERS = ("FL", "FR", "RL", "RR")
#: the roll and pitch centres at the ground: the worst case of docs/full-vehicle.md, section 6
GROUND = {"*.h_rc_f": 0.0, "*.h_rc_r": 0.0, "*.h_pc": 0.0}
#: non-regenerative drives on all eight actuators
NONREGEN = {**{f"vga_{c}.regenerative": False for c in CORNERS},
            **{f"em_{c}.regenerative": False for c in CORNERS}}


def hold_default() -> bool:
    """The VgaActuator FMU's default of its fixed Boolean ``hold``."""
    from ..fmi.models.vga_actuator_fmu import VgaActuator

    return dict((b[0], b[1]) for b in VgaActuator.BOOLEANS)["hold"]


def hold_set(on: bool) -> dict:
    return {f"vga_{c}.hold": bool(on) for c in CORNERS}


def runs() -> dict:
    """key -> (scenario file stem, overrides, road class or None)."""
    from ..parameters import default

    flip = hold_set(not hold_default())
    r = {
        "cornering": ("full_car_cornering", {}, None),
        "braking": ("full_car_braking", {}, None),
        "class_C": ("full_car_iso8608_C", {}, None),
        "bump": ("full_car_bump_left", {}, None),
        "cornering_ground": ("full_car_cornering", dict(GROUND), None),
        "braking_ground": ("full_car_braking", dict(GROUND), None),
        "cornering_flip": ("full_car_cornering", dict(flip), None),
        "braking_flip": ("full_car_braking", dict(flip), None),
        "class_C_flip": ("full_car_iso8608_C", dict(flip), None),
        "class_C_nonregen": ("full_car_iso8608_C", dict(NONREGEN), None),
        # the EM actuator with its default 100 V winding on the 48 V bus (the ride scenario sets the
        # winding for 48 V): what the bus limit (M2a) costs that winding's ride
        "class_C_em100V": ("full_car_iso8608_C", {f"em_{c}.{k}": default(k) for c in CORNERS
                                                  for k in ("K_em", "R_em", "L_em", "I_max_em", "P_em", "I_em")},
                           None),
        # the EM actuator at K_m = 50 N/sqrt(W) (R_em = 4 Ohm) in the worst-case corner: the bus limit
        "cornering_ground_km50": ("full_car_cornering", {**GROUND, **{f"em_{c}.R_em": 4.0 for c in CORNERS}}, None),
    }
    for cls in ("A", "B"):
        r[f"class_{cls}"] = ("full_car_iso8608_C", {}, cls)
        r[f"class_{cls}_flip"] = ("full_car_iso8608_C", dict(flip), cls)
    return r


def _spec(key: str, backend: str) -> dict:
    """What a run folder must have been made with to be reused."""
    stem, overrides, cls = runs()[key]
    return {"key": key, "scenario": stem, "road_class": cls, "overrides": overrides,
            "hold_default": hold_default(), "backend": backend}


def _current(folder: Path, key: str, backend: str) -> bool:
    try:
        spec = json.loads((folder / "run.json").read_text())
    except (OSError, ValueError):
        return False
    return (spec == _spec(key, backend) and (folder / "results.csv").is_file()
            and (folder / "summary.json").is_file())


def run_one(key: str, results: Path, backend: str = "direct", log=print) -> Path:
    """Run ``key`` of :func:`runs` into ``results/key`` (replaced whole) and return that folder."""
    from ..cosim import run_scenario
    from ..sweep.points import road_scenario

    stem, overrides, cls = runs()[key]
    path = SCENARIOS / f"{stem}.yaml"
    out = Path(results) / key
    t0 = time.monotonic()
    if cls is None:
        res = run_scenario(str(path), backend=backend, overrides=overrides or None, out_dir=out, plots=False)
    else:
        doc, extra = road_scenario({"road.class": cls}, str(path))
        res = run_scenario(doc, backend=backend, overrides={**extra, **overrides} or None, out_dir=out,
                           plots=False, base_dir=SCENARIOS)
    (out / "run.json").write_text(json.dumps(_spec(key, backend), indent=1))
    log(f"{key}: {time.monotonic() - t0:.0f} s -> {out}")
    return res.out_dir or out


def ensure(results: Path, keys=None, backend: str = "direct", fresh: bool = False, log=print) -> dict:
    """The folders of the runs ``keys`` (default: all), running those missing or made otherwise (another
    spec, another default of the hold), or all (``fresh``). Not a check of the code: after a model
    change run them afresh."""
    out = {}
    for key in keys or runs():
        d = Path(results) / key
        if fresh or not _current(d, key, backend):
            run_one(key, results, backend, log)
        out[key] = d
    return out


if __name__ == "__main__":  # its command line: vga_fmu.cli.fullcar
    from vga_fmu.cli.fullcar import runs_main

    raise SystemExit(runs_main())
