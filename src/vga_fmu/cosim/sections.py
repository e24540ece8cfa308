"""Checking the sections of a scenario that are not components: simulation, record, events,
summary metrics and plots, and whether the run fits in memory.

Every limit here is stated in its message (the number refused and the bound),
so that a scenario that would not fit or would never end is refused before
anything is loaded.
"""

from __future__ import annotations

import math
import os
import re

from .components import check_contract_parameters, parse_inputs, parameter_value, parse_ref
from .plotspec import PANEL_VIEW, panel_view
from .problems import integer_ratio, checked_number, Problems, unknown_keys
from .signals import as_number
from .spec import GRID_TOL, ALGORITHMS, METRIC_OPTIONS, METRICS, Component, Event, Metric, Plot
from .yamlread import short

#: most communication steps a run may take (the grid and every input signal are sampled whole)
MAX_STEPS = 10 ** 9


def memory_budget() -> int:
    """Bytes a run may use for its grid, sampled inputs and records: half the machine's memory.

    ``VGA_FMU_MEMORY_LIMIT`` (bytes) sets another bound.
    """
    env = os.environ.get("VGA_FMU_MEMORY_LIMIT")
    if env:
        try:
            return int(float(env))
        except ValueError:
            pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2
    except (AttributeError, ValueError, OSError):
        return 4 * 1024 ** 3


def memory_estimate(n_steps: int, rec_interval: int, n_record: int, n_inputs: int) -> int:
    """Bytes a run of ``n_steps`` needs, about: the time grid, each input sampled on it (numpy and
    the list the master reads, ~48 bytes a value) and the record (kept and returned, 16 bytes a value)."""
    points = n_steps + 1
    rows = n_steps // max(1, rec_interval) + 1
    return 8 * points + 48 * points * n_inputs + 16 * rows * (n_record + 1)


def _bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if n < 1024 or unit == "EiB":
            return f"{n:.1f} {unit}" if n < 1e6 else f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} EiB"


def check_resources(P: Problems, stop, step, rec_interval, record, inputs):
    """Refuse a run that would not fit in memory (checked after the record is known)."""
    if not P.time_ok:
        return
    n = int(round(stop / step))
    need = memory_estimate(n, rec_interval, len(record), len(inputs))
    budget = memory_budget()
    source = "VGA_FMU_MEMORY_LIMIT" if os.environ.get("VGA_FMU_MEMORY_LIMIT") else "half this machine's memory"
    if need > budget:
        P.add("simulation", f"stop_time {stop:g} s / step {step:g} s = {n:.4g} steps needs about {_bytes(need)} "
                            f"of memory ({len(inputs)} input signals sampled on the whole grid, {len(record)} "
                            f"variables recorded every {rec_interval} steps), more than the {_bytes(budget)} "
                            f"a run may use ({source}): shorten stop_time, lengthen step "
                            f"or record.interval")


def parse_simulation(doc, P: Problems, comps):
    sim = doc.get("simulation")
    if not isinstance(sim, dict):
        P.add("simulation", "missing or not a mapping: needs stop_time and step")
        P.time_ok = False
        return 1.0, 1.0, "gauss-seidel"
    unknown_keys(sim, ("stop_time", "step", "algorithm"), "simulation", P, "simulation section")
    stop = checked_number(sim.get("stop_time"), "simulation.stop_time", P, positive=True) \
        if "stop_time" in sim else None
    if "stop_time" not in sim:
        P.add("simulation.stop_time", "missing")
    step = checked_number(sim.get("step"), "simulation.step", P, positive=True) if "step" in sim else None
    if "step" not in sim:
        P.add("simulation.step", "missing (the base communication step, s)")
    algorithm = sim.get("algorithm", "gauss-seidel")
    if algorithm not in ALGORITHMS:
        P.add("simulation.algorithm", f"must be one of {', '.join(ALGORITHMS)}, got {short(algorithm)}")
        algorithm = "gauss-seidel"
    P.time_ok = stop is not None and step is not None
    if stop is not None and step is not None:
        if stop / step > MAX_STEPS:
            P.time_ok = False
            P.add("simulation", f"stop_time {stop:g} s / step {step:g} s = {stop / step:.4g} communication "
                                f"steps: more than the {MAX_STEPS:.0e} a run may take (limit {MAX_STEPS:.0e}; "
                                f"the time grid alone would need {_bytes(8.0 * (stop / step + 1))} of memory): "
                                f"shorten stop_time or lengthen step")
        elif step > stop:
            P.time_ok = False
            P.add("simulation.step", f"step {step:g} s is longer than the stop time {stop:g} s")
        elif integer_ratio(stop, step) is None:
            P.time_ok = False
            P.add("simulation.step", f"step {step:g} s does not divide the stop time {stop:g} s "
                                     f"({stop:g} / {step:g} = {stop / step:.6g})")
        else:
            for comp in comps.values():
                h = comp.step_multiple * step
                if comp.step_multiple > 1 and integer_ratio(stop, h) is None:
                    P.add(f"components.{comp.name}.step_multiple",
                          f"its step {comp.step_multiple} x {step:g} s = {h:g} s does not divide the stop "
                          f"time {stop:g} s")
    return (stop or 1.0), (step or 1.0), algorithm


def parse_record(doc, P: Problems, comps, inputs, step, stop):
    rec = doc.get("record", {}) or {}
    if not isinstance(rec, dict):
        P.add("record", "must be a mapping with 'interval' and 'variables'")
        rec = {}
    unknown_keys(rec, ("interval", "variables"), "record", P, "record section")
    k = 1
    if "interval" in rec:
        iv = checked_number(rec["interval"], "record.interval", P, positive=True)
        if iv is not None and P.time_ok:
            m = integer_ratio(iv, step)
            if m is None:
                P.add("record.interval", f"interval {iv:g} s is not a whole multiple of the step {step:g} s")
            elif integer_ratio(stop, iv) is None:
                P.add("record.interval", f"interval {iv:g} s does not divide the stop time {stop:g} s")
            else:
                k = m
    names = rec.get("variables")
    if names is None:  # default: every output, then every external input
        names = [f"{c.name}.{v.name}" for c in comps.values() for v in c.interface.of("output")
                 if v.type == "Real"]
        names += [f"{c}.{v}" for (c, v) in inputs]
        return k, names
    if not isinstance(names, list) or not names:
        P.add("record.variables", "must be a non-empty list of component.variable")
        return k, []
    out, seen = [], set()
    for i, ref in enumerate(names):
        path = f"record.variables[{i}]"
        r = parse_ref(ref, path, P, comps, ("output", "input"))
        if r is None:
            P.bad_records.add(ref)
            continue
        if r[1].type != "Real":
            P.add(path, f"{ref} is {r[1].type}: only Real variables are recorded")
            continue
        if ref in seen:
            P.add(path, f"{ref} is listed twice")
            continue
        seen.add(ref)
        out.append(ref)
    return k, out


def parse_events(doc, P: Problems, comps, inputs, step, stop, base) -> list:
    raw = doc.get("events", []) or []
    if not isinstance(raw, list):
        P.add("events", "must be a list of {time: ..., set: {...}, inputs: {...}}")
        return []
    events = []
    for i, e in enumerate(raw):
        path = f"events[{i}]"
        if not isinstance(e, dict):
            P.add(path, "must be a mapping with 'time' and 'set' and/or 'inputs'")
            continue
        unknown_keys(e, ("time", "set", "inputs"), path, P, "event")
        if "time" not in e:
            P.add(path, "missing 'time'")
            continue
        t = checked_number(e["time"], f"{path}.time", P)
        if t is None:
            continue
        if not P.time_ok:
            t = 0.0
        if not 0.0 <= t < stop:
            P.add(f"{path}.time", f"{t:g} s is outside the run [0, {stop:g}) s")
            continue
        k = round(t / step)
        if abs(t / step - k) > GRID_TOL * max(1.0, t / step):
            P.add(f"{path}.time", f"{t:g} s is not on the communication grid (a multiple of {step:g} s)")
            continue
        ev = Event(time=t, step=int(k))
        if "set" not in e and "inputs" not in e:
            P.add(path, "an event needs 'set' (parameters) and/or 'inputs' (signals)")
            continue
        sets = e.get("set", {}) or {}
        if not isinstance(sets, dict):
            P.add(f"{path}.set", "must be a mapping of component.parameter -> value")
            sets = {}
        for ref, value in sets.items():
            sp = f"{path}.set.{ref}"
            if not isinstance(ref, str) or "." not in ref:
                P.add(sp, f"must be 'component.parameter', got {short(ref)}")
                continue
            cname, pname = ref.split(".", 1)
            comp = comps.get(cname)
            if comp is None:
                P.add(sp, f"unknown component {short(cname)} (components: {', '.join(comps)})")
                continue
            v = parameter_value(comp, pname, value, sp, P, initial=False)
            if v is not None:
                if comp.contract:
                    trial = Component(comp.name, comp.model, comp.interface, {**comp.parameters, pname: v})
                    check_contract_parameters(trial, sp, P)
                ev.parameters[(cname, pname)] = v
        new_inputs = e.get("inputs")
        if new_inputs is not None:
            got = parse_inputs(new_inputs, f"{path}.inputs", P, comps, base, fed_by_connection=None)
            for key in got:
                if key not in inputs:
                    P.add(f"{path}.inputs.{key[0]}.{key[1]}",
                          "only an input with a signal under 'inputs' can get a new signal in an event")
            ev.inputs = {k: s for k, s in got.items() if k in inputs}
        events.append(ev)
    events.sort(key=lambda ev: ev.step)
    return events


def parse_metrics(doc, P: Problems, record, stop, comps=None, dt=None) -> list:
    raw = doc.get("summary", {}) or {}
    if not isinstance(raw, dict):
        P.add("summary", f"must be a mapping of metric name -> {{{'|'.join(METRICS)}: ...}}")
        return []
    out = []
    recorded = set(record)
    for mname, spec in raw.items():
        path = f"summary.{mname}"
        if not isinstance(spec, dict):
            P.add(path, f"must be a mapping with one of {', '.join(METRICS)} and optional from, to")
            continue
        kinds = [k for k in spec if k in METRICS]
        unknown = [k for k in spec if k not in METRICS and k not in METRIC_OPTIONS]
        for k in unknown:
            P.add(f"{path}.{k}", f"unknown key (a metric takes one of {', '.join(METRICS)}, and "
                                 f"{', '.join(METRIC_OPTIONS)})")
        if len(kinds) != 1:
            if not unknown:
                P.add(path, f"needs exactly one of {', '.join(METRICS)}")
            continue
        kind = kinds[0]
        what = spec[kind]
        a = b = None
        if isinstance(what, str):
            a = what
        elif isinstance(what, list) and len(what) == 2 and all(isinstance(x, str) for x in what):
            a, b = what
        elif (isinstance(what, dict) and list(what) == ["sum"] and isinstance(what["sum"], list)
              and what["sum"] and all(isinstance(x, str) for x in what["sum"])):
            terms = tuple(what["sum"])  # e.g. the energy of four actuators
            a = terms[0]
        else:
            P.add(f"{path}.{kind}", "must be a recorded variable, [a, b] for the difference a - b, or "
                                    "{sum: [a, b, ...]} for the sum")
            continue
        if not isinstance(what, dict):
            terms = ()
        bad = False
        for x in (b,) + (terms or (a,)):
            if x is not None and x not in recorded:
                if x not in P.bad_records:
                    P.add(f"{path}.{kind}", f"{x} is not recorded (add it to record.variables)")
                bad = True
        if kind == "energy_split" and not bad:
            bad = _check_energy_split(a, terms, f"{path}.{kind}", P, recorded, comps)
        t0 = checked_number(spec.get("from", 0.0), f"{path}.from", P)
        t1 = checked_number(spec["to"], f"{path}.to", P) if "to" in spec else None
        divisor = parse_divisor(spec["divide_by"], f"{path}.divide_by", P, comps or {}) \
            if "divide_by" in spec else 1.0
        unit = spec.get("unit")
        if unit is not None and not isinstance(unit, str):
            P.add(f"{path}.unit", f"must be text (the unit of the result), got {short(unit)}")
            bad = True
        if kind == "rms_wk" and dt is not None and P.time_ok:
            from ..vehicle.comfort import WEIGHTINGS

            dt_max = 0.25 / WEIGHTINGS["Wk"]["f2"]
            if dt > dt_max * (1 + 1e-9):
                P.add(f"{path}.rms_wk", f"the record interval {dt:g} s does not resolve the Wk band limit "
                                        f"(100 Hz): record at most every {dt_max:g} s")
                bad = True
        if t0 is None or ("to" in spec and t1 is None) or bad or divisor is None:
            continue
        if not P.time_ok:
            continue
        if not 0.0 <= t0 < stop:
            P.add(f"{path}.from", f"{t0:g} s is outside the run [0, {stop:g}) s")
            continue
        if t1 is not None and not t0 < t1 <= stop:
            P.add(f"{path}.to", f"must lie in ({t0:g}, {stop:g}] s")
            continue
        div_text = None if "divide_by" not in spec else str(spec["divide_by"])
        out.append(Metric(str(mname), kind, a, b, t0, t1, div_text, divisor, unit, terms))
    return out


def _check_energy_split(a, terms, path, P: Problems, recorded, comps) -> bool:
    """An energy_split metric names the actuators' E_bus ({sum: [vga_FL.E_bus, ...]}); each one's audit
    terms (vga_fmu.energy.TERMS, those its FMU has) must be recorded. True when bad."""
    from ..energy import BUS, term_variables

    bad = False
    for x in terms or (a,):
        cname, _, vname = x.partition(".")
        if vname != BUS:
            P.add(path, f"{x}: an energy split names each actuator's {BUS}")
            bad = True
            continue
        comp = (comps or {}).get(cname)
        if comp is None:
            continue
        have = comp.interface.variables
        for ref in term_variables(cname, lambda r: r.partition(".")[2] in have):
            if ref not in recorded:
                P.add(path, f"{ref} is not recorded (the split of {cname} needs it: add it to record.variables)")
                bad = True
    return bad


def parse_divisor(expr, path, P: Problems, comps) -> float | None:
    """The value of a metric's ``divide_by``: a number, or an expression of numbers and
    ``component.parameter`` (start values) with + - * / and parentheses."""
    import ast

    x = as_number(expr)
    if x is None:
        if not isinstance(expr, str):
            P.add(path, f"must be a number or an expression of component.parameter values, got {short(expr)}")
            return None
        try:
            tree = ast.parse(expr, mode="eval")
        except SyntaxError:
            P.add(path, f"cannot read the expression {short(expr)} (numbers, component.parameter, + - * / ( ))")
            return None
        ops = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
               ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b}

        def ev(node):
            if isinstance(node, ast.Expression):
                return ev(node.body)
            if isinstance(node, ast.Constant) and as_number(node.value) is not None:
                return float(node.value)
            if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
                v = ev(node.operand)
                return None if v is None else (-v if isinstance(node.op, ast.USub) else v)
            if isinstance(node, ast.BinOp) and type(node.op) in ops:
                a, b = ev(node.left), ev(node.right)
                if a is None or b is None:
                    return None
                if isinstance(node.op, ast.Div) and b == 0.0:
                    P.add(path, f"{short(expr)} divides by zero")
                    return None
                return ops[type(node.op)](a, b)
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                cname, pname = node.value.id, node.attr
                comp = comps.get(cname)
                if comp is None:
                    if cname not in P.broken:
                        P.add(path, f"unknown component {short(cname)} in {short(expr)} (components: {', '.join(comps)})")
                    return None
                v = comp.interface.variables.get(pname)
                if v is None or v.causality != "parameter" or v.type != "Real":
                    P.add(path, f"{cname}.{pname} in {short(expr)} is not a Real parameter of {comp.model}")
                    return None
                return float(comp.parameters.get(pname, v.start))
            P.add(path, f"{short(expr)}: only numbers, component.parameter, + - * / and parentheses are allowed")
            return None

        x = ev(tree)
        if x is None:
            return None
    if not (math.isfinite(x) and x != 0.0):
        P.add(path, f"must be a finite, non-zero divisor, got {short(expr)} = {x}")
        return None
    return x


def parse_plots(doc, P: Problems, record) -> list:
    raw = doc.get("plots", []) or []
    if not isinstance(raw, list):
        P.add("plots", "must be a list of {file: name.png, panels: [...]}")
        return []
    out, recorded, files = [], set(record), set()
    for i, spec in enumerate(raw):
        path = f"plots[{i}]"
        if not isinstance(spec, dict):
            P.add(path, "must be a mapping with 'file' and 'panels' (or 'y')")
            continue
        unknown_keys(spec, ("file", "title", "panels", "y", "ylabel", "columns"), path, P, "plot")
        columns = spec.get("columns")
        if columns is not None and (isinstance(columns, bool) or not isinstance(columns, int) or columns < 1):
            P.add(f"{path}.columns", f"must be a whole number of panels per row >= 1, got {short(columns)}")
            columns = None
        f = spec.get("file")
        if not isinstance(f, str) or not re.match(r"^[A-Za-z0-9_.-]+\.png$", f):
            P.add(f"{path}.file", f"must be a plain file name ending in .png, got {short(f)}")
            continue
        if f in files:
            P.add(f"{path}.file", f"{f} is used by another plot")
            continue
        files.add(f)
        panels = spec.get("panels")
        if panels is None and "y" in spec:
            panels = [{"y": spec["y"], "ylabel": spec.get("ylabel")}]
        if not isinstance(panels, list) or not panels:
            P.add(path, "needs 'panels' (a list of {y: [...]}) or 'y'")
            continue
        good = []
        for j, panel in enumerate(panels):
            pp = f"{path}.panels[{j}]"
            if not isinstance(panel, dict) or "y" not in panel:
                P.add(pp, "must be a mapping with 'y' (recorded variables)")
                continue
            unknown_keys(panel, ("y", "ylabel", "title", "labels", "bars") + PANEL_VIEW, pp, P, "panel")
            view = panel_view(panel, pp, P)
            if view is None:
                continue
            bars = panel.get("bars")
            if bars is not None and bars not in ("delta", "last", "energy_split"):
                P.add(f"{pp}.bars", f"must be 'delta' (each y's change over the run), 'last' (its last "
                                    f"value) or 'energy_split' (stacked terms of each y = actuator.E_bus, "
                                    f"summed per label), got {short(bars)}")
                continue
            ys = panel["y"] if isinstance(panel["y"], list) else [panel["y"]]
            ok = True
            for k, y in enumerate(ys):
                if y not in recorded:
                    if y not in P.bad_records:
                        P.add(f"{pp}.y[{k}]", f"{short(y)} is not recorded (add it to record.variables)")
                    ok = False
            labels = panel.get("labels")
            if labels is not None and (not isinstance(labels, list) or len(labels) != len(ys)):
                P.add(f"{pp}.labels", f"must be a list of {len(ys)} labels, one per y")
                ok = False
            if ok:
                good.append({"y": ys, "ylabel": panel.get("ylabel"), "title": panel.get("title"),
                             "labels": labels, "bars": bars, **view})
        if len(good) == len(panels):
            out.append(Plot(f, str(spec.get("title", "")), good, columns))
    return out
