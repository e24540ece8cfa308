"""Scenario expectations (the ``expect`` section): bounds on summary metrics that make a run pass or fail.

An expectation names a metric of the scenario's ``summary`` and holds it to
bounds::

    expect:
      rms_force_error: {max: 10.0, reason: "..."}            # value <= 10
      mean_power: {min: 300, max: 500}                        # 300 <= value <= 500
      peak_force: {value: 3933.5, abs_tol: 50}                # |value - 3933.5| <= 50
      energy: {value: 80.0, rel_tol: 0.05}                    # |value - 80| <= 0.05 * 80

``min`` and ``max`` are inclusive. ``value`` takes a tolerance, ``abs_tol``
and/or ``rel_tol`` (the larger of ``abs_tol`` and ``rel_tol * |value|``, as
:func:`math.isclose`), and may be combined with ``min``/``max``. ``reason``
says why the bound is what it is (the margin and where it comes from); it is
printed with the result. A metric that is not a number (NaN: an empty window)
fails every expectation.

:func:`parse` checks the section while the scenario is validated (names the
file, the key and what is wrong, like every scenario problem);
:func:`evaluate` turns the computed metrics into :class:`vga_fmu.checks.CheckResult`
records, one per expectation, named ``expect.<metric>``.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from ..checks import CheckResult, format_value
from .problems import checked_number, Problems
from .yamlread import short

#: the bound keys of an expectation, and its optional text
BOUNDS = ("min", "max", "value", "abs_tol", "rel_tol")
KEYS = BOUNDS + ("reason",)


@dataclass(frozen=True)
class Expectation:
    """Bounds on one summary metric (see the module docstring)."""

    metric: str
    min: float | None = None
    max: float | None = None
    value: float | None = None
    abs_tol: float | None = None
    rel_tol: float | None = None
    reason: str = ""

    @property
    def tolerance(self) -> float | None:
        """The allowed distance from ``value``: max(abs_tol, rel_tol |value|); None without a value."""
        if self.value is None:
            return None
        return max(self.abs_tol or 0.0, (self.rel_tol or 0.0) * abs(self.value))

    def bound_text(self, unit: str = "") -> str:
        """The bound as a CI line shows it: ``<= 10 N``, ``in [300, 500] W``, ``3933.5 +- 50 N``."""
        parts = []
        if self.value is not None:
            parts.append(f"{format_value(self.value)} +- {format_value(self.tolerance, unit)}")
        if self.min is not None and self.max is not None:
            parts.append(f"in [{format_value(self.min)}, {format_value(self.max)}]{' ' + unit if unit else ''}")
        elif self.min is not None:
            parts.append(f">= {format_value(self.min, unit)}")
        elif self.max is not None:
            parts.append(f"<= {format_value(self.max, unit)}")
        return " and ".join(parts)

    def violation(self, x: float, unit: str = "") -> str | None:
        """Why ``x`` breaks the bounds (None: it keeps them)."""
        if not isinstance(x, (int, float)) or math.isnan(x):
            return "the metric is not a number (NaN: no samples in its window?)"
        if self.min is not None and x < self.min:
            return f"below the min {format_value(self.min, unit)} by {format_value(self.min - x, unit)}"
        if self.max is not None and x > self.max:
            return f"above the max {format_value(self.max, unit)} by {format_value(x - self.max, unit)}"
        if self.value is not None:
            d = abs(x - self.value)
            if not d <= self.tolerance:
                return (f"{format_value(d, unit)} from {format_value(self.value, unit)}, more than the "
                        f"tolerance {format_value(self.tolerance, unit)}")
        return None

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("metric",) + KEYS if getattr(self, k) not in (None, "")}


def parse(doc: dict, P: Problems, summary_names) -> list[Expectation]:
    """The ``expect`` section of a scenario mapping, checked; problems go to ``P``.

    Parameters
    ----------
    doc : dict
        The merged scenario mapping.
    P : Problems
        Where each problem is reported (file, ``expect.<metric>.<key>``, what is wrong).
    summary_names : iterable of str
        The metric names the scenario's ``summary`` defines (valid or not: a metric
        whose own definition has a problem is reported there, not again here).
    """
    raw = doc.get("expect")
    if raw is None:
        return []
    names = [str(n) for n in summary_names]
    if not isinstance(raw, dict):
        P.add("expect", "must be a mapping of summary metric name -> {min, max, value, abs_tol, rel_tol, "
                        f"reason}}, got {short(raw)}")
        return []
    out = []
    for metric, spec in raw.items():
        path = f"expect.{str(metric)[:80]}"
        ok = True
        if str(metric) not in names:
            close = difflib.get_close_matches(str(metric), names, n=1)
            hint = f" (did you mean {short(close[0])}?)" if close else ""
            known = ", ".join(names) if names else "none: add a summary section"
            P.add(path, f"no summary metric {short(metric)}{hint}; the summary defines: {known}")
            ok = False
        if not isinstance(spec, dict):
            P.add(path, "must be a mapping of bounds: min, max, or value with abs_tol and/or rel_tol "
                        f"(and an optional reason), got {short(spec)}")
            continue
        unknown = [k for k in spec if k not in KEYS]
        for k in unknown:
            P.add(f"{path}.{str(k)[:80]}", f"unknown key (an expectation takes: {', '.join(KEYS)})")
        b = {}
        for k in BOUNDS:
            if k in spec:
                v = checked_number(spec[k], f"{path}.{k}", P)
                if v is None:
                    ok = False
                b[k] = v
        reason = spec.get("reason", "")
        if not isinstance(reason, str):
            P.add(f"{path}.reason", f"must be text (why the bound is what it is), got {short(reason)}")
            ok = False
        if not ok:
            continue
        if "value" not in b and ("abs_tol" in b or "rel_tol" in b):
            tol = "abs_tol" if "abs_tol" in b else "rel_tol"
            P.add(f"{path}.{tol}", "a tolerance needs the value it is around: add value")
            continue
        if not any(k in b for k in ("min", "max", "value")):
            P.add(path, "needs a bound: min, max, or value with abs_tol and/or rel_tol")
            continue
        if "value" in b and "abs_tol" not in b and "rel_tol" not in b:
            P.add(f"{path}.value", "needs a tolerance: abs_tol and/or rel_tol (an exact float equality "
                                   "would be a test of rounding)")
            continue
        bad = False
        for tol in ("abs_tol", "rel_tol"):
            if tol in b and b[tol] < 0:
                P.add(f"{path}.{tol}", f"must be >= 0, got {short(spec[tol])}")
                bad = True
        if "min" in b and "max" in b and b["min"] > b["max"]:
            P.add(path, f"min {b['min']:g} is greater than max {b['max']:g}: no value can pass")
            bad = True
        if not bad and not unknown:
            out.append(Expectation(str(metric), reason=reason.strip(), **b))
    return out


def evaluate(expectations, values: dict, definitions: dict | None = None) -> list[CheckResult]:
    """One :class:`CheckResult` per expectation, named ``expect.<metric>``.

    Parameters
    ----------
    expectations : list of Expectation
    values : dict
        Metric name -> value (``RunResult.metrics``).
    definitions : dict, optional
        Metric name -> definition (``summary["metric_definitions"]``), for the unit.
    """
    out = []
    for e in expectations:
        unit = ((definitions or {}).get(e.metric) or {}).get("unit") or ""
        unit = "" if unit == "1" else unit  # a ratio: no unit shown
        x = values.get(e.metric, float("nan"))
        why = e.violation(x, unit)
        name = f"expect.{e.metric}"
        value, bound = format_value(x, unit), e.bound_text(unit)
        if why is None:
            out.append(CheckResult(name, "pass", value, bound, e.reason))
        else:
            msg = f"{e.metric} = {value}: {why}" + (f" (reason for the bound: {e.reason})" if e.reason else "")
            out.append(CheckResult(name, "fail", value, bound, msg))
    return out


def as_records(expectations, results, values: dict) -> list[dict]:
    """The outcome of each expectation as plain data, for summary.json: the bounds as given, the
    measured value, the status and the line's value, bound and message texts."""
    return [dict(e.as_dict(), measured=values.get(e.metric), status=r.status, value_text=r.value,
                 bound_text=r.bound, message=r.message)
            for e, r in zip(expectations, results)]
