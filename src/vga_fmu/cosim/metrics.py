"""Scenario metrics (the ``summary`` section) computed from the recorded results.

A metric applies one of ``rms``, ``max_abs``, ``max``, ``min``, ``mean`` to a
recorded variable, or to the difference a - b of two, over the samples with
``from <= t < to`` (``to`` defaults to the stop time, so a window of whole
periods holds each period once). ``integral`` is the trapezoidal integral over
``from <= t <= to``, ``delta`` the change x(last) - x(first) over the samples of
that same closed window (e.g. the energy taken from an energy output) and
``mean_rate`` that change over the time between them (e.g. the mean power from
an energy output: exact where sampling a power output at the communication
points is not).
``energy_split`` (of ``{sum: [actuator.E_bus, ...]}``) is the energy audit
(A1) of those actuators over the window, a dict of terms with the residual and
its closure (:func:`vga_fmu.energy.split`).
``rms_wk`` is the RMS over ``from <= t < to`` of the signal weighted by ISO
2631-1 Wk (:mod:`vga_fmu.vehicle.comfort`), the filter run over the whole record from
t = 0. ``divide_by`` divides the result by a number or by an expression of
parameters (start values), e.g. ``(car.m_s + car.m_u) * car.g``; ``unit``
states the unit of the result.
"""

from __future__ import annotations

import numpy as np


def _unit(scenario, ref: str) -> str | None:
    cn, vn = ref.split(".", 1)
    return scenario.components[cn].interface.variables[vn].unit


def compute(scenario, data: np.ndarray) -> tuple[dict, dict]:
    """(name -> value, name -> definition) of every metric of ``scenario``."""
    values, defs = {}, {}
    t = data["time"]
    for m in scenario.metrics:
        terms = getattr(m, "terms", ())
        if terms:
            x = np.sum([data[v] for v in terms], axis=0)
        else:
            x = data[m.a] - data[m.b] if m.b is not None else data[m.a]
        t1 = m.t_to if m.t_to is not None else scenario.stop_time
        eps = 1e-9 * scenario.step
        if m.kind in ("integral", "delta", "mean_rate", "energy_split"):
            sel = (t >= m.t_from - eps) & (t <= t1 + eps)
        else:
            sel = (t >= m.t_from - eps) & (t < t1 - eps)
        xs, ts = x[sel], t[sel]
        if xs.size == 0:
            v = float("nan")
        elif m.kind == "energy_split":
            from ..energy import split

            v = split(data, [r.split(".", 1)[0] for r in (terms or (m.a,))], sel)
        elif m.kind == "rms_wk":
            from ..vehicle.comfort import weight

            y = weight(x, scenario.record_interval * scenario.step)[sel]  # filtered from t = 0
            v = float(np.sqrt(np.mean(y * y)))
        elif m.kind == "delta":
            v = float(xs[-1] - xs[0])
        elif m.kind == "mean_rate":
            v = float((xs[-1] - xs[0]) / (ts[-1] - ts[0])) if xs.size > 1 else float("nan")
        elif m.kind == "rms":
            v = float(np.sqrt(np.mean(xs * xs)))
        elif m.kind == "max_abs":
            v = float(np.max(np.abs(xs)))
        elif m.kind == "max":
            v = float(np.max(xs))
        elif m.kind == "min":
            v = float(np.min(xs))
        elif m.kind == "mean":
            v = float(np.mean(xs))
        else:  # integral
            v = float(np.sum(0.5 * (xs[1:] + xs[:-1]) * np.diff(ts))) if xs.size > 1 else 0.0
        unit = _unit(scenario, m.a)
        if m.kind == "integral" and unit is not None:
            unit = f"{unit}.s"
        if m.kind == "energy_split":
            unit = "J"
        if m.kind == "mean_rate" and unit is not None:
            unit = {"J": "W", "m": "m/s"}.get(unit, f"{unit}/s")
        divide_by = getattr(m, "divide_by", None)
        if divide_by is not None:
            v = v / m.divisor
            unit = None
        if getattr(m, "unit", None) is not None:
            unit = m.unit
        values[m.name] = v
        of = " + ".join(terms) if terms else m.a if m.b is None else f"{m.a} - {m.b}"
        defs[m.name] = {"kind": m.kind, "of": of,
                        "from": m.t_from, "to": t1, "samples": int(xs.size), "unit": unit}
        if m.kind == "rms_wk":
            defs[m.name]["weighting"] = "ISO 2631-1 Wk, filtered from t = 0"
        if divide_by is not None:
            defs[m.name]["divide_by"] = divide_by
            defs[m.name]["divisor"] = m.divisor
    return values, defs
