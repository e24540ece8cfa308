"""The package's own point functions (``vga_fmu.sweep:scenario_point``, ``:kinematics_point``, ``:road_point``).

A point function may carry ``check(values, scenario)``: the sweep calls it for every point before anything
runs, and a ScenarioError it raises is reported as the point's problems.
"""

from __future__ import annotations

import math
from pathlib import Path


def scenario_point(values: dict, scenario: str | None) -> dict:
    """Default point function: run the scenario with ``values`` as overrides; its metrics.

    A metric that is a mapping of numbers (an ``energy_split``: the audit's terms) becomes one
    metric per term, ``name.term`` (``vga_energy_split.friction``), so a sweep table holds numbers only.
    """
    from ..cosim import run_scenario

    return _numbers(run_scenario(scenario, overrides=values).metrics)


def _numbers(metrics: dict) -> dict:
    """The metrics with each mapping of numbers (an energy split) spread into ``name.term`` entries."""
    out = {}
    for name, v in metrics.items():
        if isinstance(v, dict):
            out.update({f"{name}.{k}": x for k, x in v.items()})
        else:
            out[name] = v
    return out


def kinematics_point(values: dict, scenario: str | None = None) -> dict:
    """Steady-state kinematics at one (alpha_deg, gamma_deg): F_act [N], M_d [N.m], c_eff [N/mm].

    A point function that needs no scenario: for quick design sweeps of Table I
    (any ``Geometry`` parameter may be given as a value too, e.g. ``l_b``).
    """
    from .. import kinematics
    from ..parameters import Geometry, group_fields

    g = Geometry(**{k: v for k, v in values.items() if k in group_fields(Geometry)})
    a, gm = math.radians(float(values.get("alpha_deg", 0.0))), math.radians(float(values.get("gamma_deg", 0.0)))
    fa, md, ls, fs, ce = kinematics.Kinematics(g).evaluate(a, gm)
    return {"F_act_N": fa, "M_d_Nm": md, "l_s_m": ls, "F_spring_N": fs, "c_eff_N_per_mm": ce / 1000.0}


def _scenario_check(values: dict, scenario: str | None) -> None:
    """Check a point of :func:`scenario_point` before anything runs (raises ScenarioError)."""
    from ..cosim import load_scenario

    load_scenario(scenario, overrides=values)


scenario_point.check = _scenario_check

#: the keys :func:`road_point` takes besides the master's overrides
ROAD_KEYS = ("road.class", "road.speed_kmh")


def road_scenario(values: dict, scenario: str) -> tuple[dict, dict]:
    """The scenario with its ISO 8608 road inputs at the point's road class and speed; the other overrides.

    Every input of the scenario file given as ``{iso8608: {...}}`` gets ``class`` from ``road.class``
    and ``speed_kmh`` from ``road.speed_kmh`` (each only if given); a ``delay`` (a rear wheel on its
    front wheel's track) is scaled by old speed / new speed, so that the distance between the axles
    stays the same. The remaining values are the master's overrides. Returns (the scenario mapping,
    the overrides).
    """
    from ..cosim.yamlread import read

    doc = read(Path(scenario))
    road = {k: values[k] for k in ROAD_KEYS if k in values}
    overrides = {k: v for k, v in values.items() if k not in ROAD_KEYS}
    inputs = doc.get("inputs") if isinstance(doc, dict) else None
    hits = 0
    for name, sig in (inputs or {}).items():
        if not (isinstance(sig, dict) and isinstance(sig.get("iso8608"), dict)):
            continue
        spec = dict(sig["iso8608"])  # YAML anchors share one mapping between inputs: a copy each
        if "road.class" in road:
            spec["class"] = road["road.class"]
        if "road.speed_kmh" in road:
            v = float(road["road.speed_kmh"])
            if "delay" in spec and isinstance(spec.get("speed_kmh"), (int, float)) and v > 0:
                spec["delay"] = float(spec["delay"]) * float(spec["speed_kmh"]) / v
            spec["speed_kmh"] = v
        inputs[name] = {**sig, "iso8608": spec}
        hits += 1
    if road and not hits:
        from ..cosim import ScenarioError

        raise ScenarioError([f"{scenario}: inputs: road.class / road.speed_kmh need an input given as "
                             "{iso8608: {...}} in the scenario file; there is none"])
    return doc, overrides


def road_point(values: dict, scenario: str | None) -> dict:
    """Point function of road maps: the scenario on an ISO 8608 road of class ``road.class`` at
    ``road.speed_kmh`` (:func:`road_scenario`), any other value an override of the master; its metrics."""
    from ..cosim import run_scenario

    doc, overrides = road_scenario(values, scenario)
    return _numbers(run_scenario(doc, overrides=overrides, base_dir=Path(scenario).resolve().parent).metrics)


def _road_check(values: dict, scenario: str | None) -> None:
    from ..cosim import load_scenario

    doc, overrides = road_scenario(values, scenario)
    load_scenario(doc, overrides=overrides, base_dir=Path(scenario).resolve().parent)


road_point.check = _road_check


def ride_point(values: dict, scenario: str | None) -> dict:
    """Point function of ride maps with the model-based controller: :func:`road_point`, and for each
    FullCarController of the scenario in its model mode (``ride_model`` true) the travel and tyre-load
    weights designed for the point's speed (:func:`vga_fmu.vehicle.ride_design.design_weights`: a
    speed-scheduled design, from the controller's ``f_act_ride`` and ``rho_ride`` as the scenario or
    the point sets them); for each FullCarController declared in its skyhook mode (``ride_model``
    false) the skyhook gain designed for the point's speed
    (:func:`vga_fmu.vehicle.ride_design.skyhook_gain`), unless the point sets it."""
    return ride_metrics(values, scenario)


def ride_metrics(values: dict, scenario: str, backend: str = "fmu") -> dict:
    """The metrics of :func:`ride_point`'s run on a backend ("fmu", or "direct": the same slave classes
    in this process, what the tests use)."""
    return _numbers(ride_run(values, scenario, backend=backend).metrics)


def ride_run(values: dict, scenario: str, backend: str = "fmu", record=()):
    """:func:`ride_point`'s run itself (a :class:`vga_fmu.cosim.RunResult`, nothing written), with
    ``record`` (``component.variable`` names) recorded besides the scenario's own."""
    from ..cosim import run_scenario

    doc, overrides = road_scenario(values, scenario)
    overrides.update(_ride_overrides(doc, values, overrides))
    if record:
        rec = doc.setdefault("record", {}).setdefault("variables", [])
        rec.extend(n for n in record if n not in rec)
    return run_scenario(doc, overrides=overrides, base_dir=Path(scenario).resolve().parent, backend=backend)


def _ride_overrides(doc: dict, values: dict, overrides: dict) -> dict:
    from ..parameters import default
    from ..vehicle.ride_design import design_weights, skyhook_gain

    speed = values.get("road.speed_kmh")
    if speed is None:
        speeds = [s["iso8608"].get("speed_kmh") for s in (doc.get("inputs") or {}).values()
                  if isinstance(s, dict) and isinstance(s.get("iso8608"), dict)]
        speed = speeds[0] if speeds else 3.6 * default("speed_ride")
    out = {}
    for name, comp in (doc.get("components") or {}).items():
        params = dict((comp or {}).get("parameters") or {}) if isinstance(comp, dict) else {}

        def get(k, params=params, name=name):
            return overrides.get(f"{name}.{k}", params.get(k, None))

        model = get("ride_model")
        if model is False or str(model).lower() == "false":
            # a FullCarController declared in its skyhook mode: the gain scheduled on the speed
            if f"{name}.c_sky" not in overrides:
                out[f"{name}.c_sky"] = skyhook_gain(float(speed))
            continue
        if not (model is True or str(model).lower() == "true"):
            continue
        f_act = float(get("f_act_ride") if get("f_act_ride") is not None else default("f_act_ride"))
        rho = float(get("rho_ride") if get("rho_ride") is not None else default("rho_ride"))
        w_s, w_t, r_s = design_weights(f_act, rho, float(speed))
        out.update({f"{name}.w_s_ride": w_s, f"{name}.w_t_ride": w_t, f"{name}.r_s_rear_ride": r_s,
                    f"{name}.speed_ride": float(speed) / 3.6})
    return out


def _ride_check(values: dict, scenario: str | None) -> None:
    _road_check(values, scenario)


ride_point.check = _ride_check
