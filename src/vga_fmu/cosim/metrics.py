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

Each kind is one row of :data:`KINDS` (:class:`MetricKind`: its window, its function, its unit): a new
metric is one row here; the scenario reader (:data:`METRICS`), ``vga-fmu run -v`` and the docs' list
(docs/scenarios.md, a test holds it) follow from the table.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Window:
    """What a metric function is given: the samples in the window and, for the kinds that need them,
    the whole record."""

    xs: np.ndarray  # the metric's signal in the window
    ts: np.ndarray  # their times
    x: np.ndarray  # the signal over the whole record
    sel: np.ndarray  # the window as a mask of the record
    data: np.ndarray  # the whole record (every recorded variable)
    scenario: object
    metric: object


@dataclass(frozen=True)
class MetricKind:
    """One kind of metric: its name in a scenario's ``summary``, its window (``"half-open"``:
    ``from <= t < to``; ``"closed"``: ``from <= t <= to``), its function of the window, the unit of the
    result from the variable's unit, and one line of documentation."""

    name: str
    window: str
    value: Callable[[Window], object]
    unit: Callable[[str | None], str | None]
    doc: str


def _same(unit):
    return unit


def _integral(w: Window) -> float:
    xs, ts = w.xs, w.ts
    return float(np.sum(0.5 * (xs[1:] + xs[:-1]) * np.diff(ts))) if xs.size > 1 else 0.0


def _rms_wk(w: Window) -> float:
    from ..vehicle.comfort import weight

    sc = w.scenario
    y = weight(w.x, sc.record_interval * sc.step)[w.sel]  # filtered from t = 0
    return float(np.sqrt(np.mean(y * y)))


def _mean_rate(w: Window) -> float:
    xs, ts = w.xs, w.ts
    return float((xs[-1] - xs[0]) / (ts[-1] - ts[0])) if xs.size > 1 else float("nan")


def _energy_split(w: Window) -> dict:
    from ..energy import split

    m = w.metric
    return split(w.data, [r.split(".", 1)[0] for r in (getattr(m, "terms", ()) or (m.a,))], w.sel)


#: every kind of metric, in the order the scenario reader lists them
KINDS = {k.name: k for k in (
    MetricKind("rms", "half-open", lambda w: float(np.sqrt(np.mean(w.xs * w.xs))), _same,
               "root mean square over from <= t < to"),
    MetricKind("max_abs", "half-open", lambda w: float(np.max(np.abs(w.xs))), _same,
               "largest absolute value over from <= t < to"),
    MetricKind("max", "half-open", lambda w: float(np.max(w.xs)), _same, "largest value over from <= t < to"),
    MetricKind("min", "half-open", lambda w: float(np.min(w.xs)), _same, "smallest value over from <= t < to"),
    MetricKind("mean", "half-open", lambda w: float(np.mean(w.xs)), _same, "mean over from <= t < to"),
    MetricKind("integral", "closed", _integral, lambda u: None if u is None else f"{u}.s",
               "trapezoidal integral over from <= t <= to"),
    MetricKind("rms_wk", "half-open", _rms_wk, _same,
               "RMS over from <= t < to of the signal weighted by ISO 2631-1 Wk (filtered from t = 0)"),
    MetricKind("delta", "closed", lambda w: float(w.xs[-1] - w.xs[0]), _same,
               "last minus first value over from <= t <= to"),
    MetricKind("mean_rate", "closed", _mean_rate,
               lambda u: None if u is None else {"J": "W", "m": "m/s"}.get(u, f"{u}/s"),
               "the change over from <= t <= to divided by the time between its samples"),
    MetricKind("energy_split", "closed", _energy_split, lambda u: "J",
               "the energy audit (A1) of the actuators summed, a mapping of terms with the residual and "
               "its closure"),
)}
#: the kinds' names, as a scenario's ``summary`` takes them
METRICS = tuple(KINDS)


def _unit(scenario, ref: str) -> str | None:
    cn, vn = ref.split(".", 1)
    return scenario.components[cn].interface.variables[vn].unit


def compute(scenario, data: np.ndarray) -> tuple[dict, dict]:
    """(name -> value, name -> definition) of every metric of ``scenario``."""
    values, defs = {}, {}
    t = data["time"]
    for m in scenario.metrics:
        kind = KINDS[m.kind]
        terms = getattr(m, "terms", ())
        if terms:
            x = np.sum([data[v] for v in terms], axis=0)
        else:
            x = data[m.a] - data[m.b] if m.b is not None else data[m.a]
        t1 = m.t_to if m.t_to is not None else scenario.stop_time
        eps = 1e-9 * scenario.step
        if kind.window == "closed":
            sel = (t >= m.t_from - eps) & (t <= t1 + eps)
        else:
            sel = (t >= m.t_from - eps) & (t < t1 - eps)
        xs, ts = x[sel], t[sel]
        v = float("nan") if xs.size == 0 else kind.value(Window(xs, ts, x, sel, data, scenario, m))
        unit = kind.unit(_unit(scenario, m.a))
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
