"""Checking the components, their parameters, the connections and the input signals of a scenario.

Nothing is loaded: contract components are read from their slave classes,
other FMUs from the ``modelDescription.xml`` in their archive
(:mod:`vga_fmu.cosim.interface`).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

from . import interface as itf
from .problems import Problems
from .signals import as_number, parse_signal
from .spec import NAME_PATTERN, SECTIONS, Component, Connection
from .wirings import dir_of
from .yamlread import short


def parse_components(doc, P, backend, file_dirs, base) -> dict:
    raw = doc.get("components")
    if raw is None or raw == {}:
        P.add("components", "no components: name a wiring or list components")
        return {}
    if not isinstance(raw, dict):
        P.add("components", "must be a mapping of component name -> {fmu: ...}")
        return {}
    comps = {}
    for cname, spec in raw.items():
        path = f"components.{cname}"
        P.broken.add(cname)  # until it is complete
        if not isinstance(cname, str) or not NAME_PATTERN.match(cname) or cname in SECTIONS or cname == "*":
            P.add(path, "a component name is an identifier (letters, digits, '_'), not a section name")
            continue
        if not isinstance(spec, dict):
            P.add(path, "must be a mapping with at least 'fmu'")
            continue
        for k in spec:
            if k not in ("fmu", "parameters", "step_multiple", "unconnected", "fmi"):
                P.add(f"{path}.{k}", "unknown key (a component takes: fmu, parameters, step_multiple, "
                                     "unconnected, fmi)")
        model = spec.get("fmu")
        if not isinstance(model, str) or not model:
            P.add(f"{path}.fmu", "missing: a contract name (" + ", ".join(itf.contract_names())
                                 + ") or a path to an FMI 2.0 or 3.0 co-simulation .fmu file")
            continue
        if itf.is_contract(model):
            iface = itf.contract_interface(model)
        elif model.lower().endswith(".fmu"):
            if backend == "direct":
                P.add(f"{path}.fmu", f"{model}: the direct backend runs only the vga-fmu contract "
                                     f"components ({', '.join(itf.contract_names())})")
                continue
            fpath = Path(model)
            if not fpath.is_absolute():
                fpath = dir_of(P, path, file_dirs, base) / fpath
            try:
                iface = itf.fmu_interface(fpath)
            except ValueError as e:
                P.add(f"{path}.fmu", str(e))
                continue
            model = str(fpath)
        else:
            P.add(f"{path}.fmu", f"unknown FMU {short(model)}: not a contract name "
                                 f"({', '.join(itf.contract_names())}) and not a path ending in .fmu")
            continue
        comp = Component(cname, model, iface)
        if "fmi" in spec:
            _fmi_key(comp, spec["fmi"], f"{path}.fmi", P)
        sm = spec.get("step_multiple", 1)
        if isinstance(sm, bool) or not isinstance(sm, int) or sm < 1:
            P.add(f"{path}.step_multiple", f"must be a whole number >= 1, got {short(sm)}")
        else:
            comp.step_multiple = sm
        unc = spec.get("unconnected", [])
        if not isinstance(unc, list):
            P.add(f"{path}.unconnected", "must be a list of input names")
            unc = []
        for i, u in enumerate(unc):
            v = iface.variables.get(u) if isinstance(u, str) else None
            if v is None:
                P.add(f"{path}.unconnected[{i}]", f"{model} has no variable {short(u)}")
            elif v.causality != "input":
                P.add(f"{path}.unconnected[{i}]", f"{u} is a {v.causality}, not an input")
        comp.unconnected = tuple(u for u in unc if isinstance(u, str))
        params = spec.get("parameters", {}) or {}
        if not isinstance(params, dict):
            P.add(f"{path}.parameters", "must be a mapping of parameter name -> value")
            params = {}
        for pname, value in params.items():
            v = parameter_value(comp, pname, value, f"{path}.parameters.{pname}", P, initial=True)
            if v is not None:
                comp.parameters[pname] = v
        if comp.contract and len(comp.parameters) == len(params):
            check_contract_parameters(comp, f"{path}.parameters", P)
        comps[cname] = comp
        P.broken.discard(cname)
    return comps


def _fmi_key(comp: Component, value, path, P: Problems) -> None:
    """``fmi: 2`` or ``fmi: 3``: which build of a contract component runs (docs/scenarios.md)."""
    if isinstance(value, bool) or value not in (2, 3):
        P.add(path, f"must be 2 (FMI 2.0, fmus/) or 3 (FMI 3.0, fmus/fmi3/), got {short(value)}")
    elif not comp.contract:
        P.add(path, "only for contract components: an FMU file is the version it is (its "
                    "modelDescription.xml says)")
    else:
        comp.fmi = value


def parameter_value(comp: Component, pname, value, path, P: Problems, initial: bool):
    v = comp.interface.variables.get(pname)
    if v is None:
        P.add(path, f"{comp.model} has no variable {short(pname)}" + suggest(pname, comp, "parameter"))
        return None
    if v.causality != "parameter":
        P.add(path, f"{pname} is a {v.causality}, not a parameter (wrong causality)")
        return None
    if not initial and v.variability not in ("tunable",):
        P.add(path, f"{pname} is a {v.variability} parameter: it cannot change during the run")
        return None
    if v.type == "Boolean":
        if not isinstance(value, bool):
            P.add(path, f"{pname} is a Boolean parameter: must be true or false, got {short(value)}")
            return None
        return value
    if v.type == "Integer":
        if isinstance(value, bool) or not isinstance(value, int):
            P.add(path, f"{pname} is an Integer parameter: must be a whole number, got {short(value)}")
            return None
        return value
    if v.type == "Real":
        x = as_number(value)
        if x is None or not math.isfinite(x):
            P.add(path, f"{pname} is a Real parameter: must be a finite number, got {short(value)}")
            return None
        if comp.contract:
            from ..parameters import check

            try:
                check(pname, x)
            except ValueError as e:
                P.add(path, str(e))
                return None
        return x
    P.add(path, f"{pname} is a {v.type} parameter: the master sets Real, Integer and Boolean only")
    return None


def check_contract_parameters(comp: Component, path, P: Problems):
    """Build the library model from the parameters (relations such as l_a < l), nothing loaded."""
    from ..fmi.build import slave_class

    slave = slave_class(comp.model)(instance_name=f"validate.{comp.name}", resources=None)
    for k, val in comp.parameters.items():
        setattr(slave, k, val)
    try:
        slave.make_model()
    except ValueError as e:
        P.add(path, f"{comp.model} refuses these parameters: {e}")


def suggest(name, comp: Component, causality: str) -> str:
    names = tuple(v.name for v in comp.interface.variables.values() if v.causality == causality)
    return _suggest_among(str(name)[:200], names)


@functools.lru_cache(maxsize=4096)
def _suggest_among(name: str, names: tuple) -> str:
    """A close name (asked once per name: a misspelling repeated 10^5 times costs one look-up)."""
    import difflib

    close = difflib.get_close_matches(name, names, n=1)
    return f" (did you mean {short(close[0])}?)" if close else ""


def parse_ref(ref, path, P: Problems, comps, want: tuple[str, ...] | None):
    """(component, Variable) for 'component.variable', or None with a problem."""
    if not isinstance(ref, str) or "." not in ref:
        P.add(path, f"must be 'component.variable', got {short(ref)}")
        return None
    cname, vname = ref.split(".", 1)
    comp = comps.get(cname)
    if comp is None:
        if cname not in P.broken:
            P.add(path, f"unknown component {short(cname)} (components: {', '.join(comps) or 'none'})")
        return None
    v = comp.interface.variables.get(vname)
    if v is None:
        P.add(path, f"{comp.model} has no variable {short(vname)}"
              + suggest(vname, comp, want[0] if want else "output"))
        return None
    if want is not None and v.causality not in want:
        P.add(path, f"{ref} is a{'n' if v.causality[0] in 'aeio' else ''} {v.causality}, "
                    f"expected {' or '.join(want)} (wrong causality)")
        return None
    return comp, v


def parse_connections(doc, P: Problems, comps, claimed: set) -> tuple[list, dict]:
    from .problems import Grouped

    P = Grouped(P, "connections")  # a problem shared by many connections: once, with a count
    try:
        return _connections_grouped(doc, P, comps, claimed)
    finally:
        P.flush()


def _connections_grouped(doc, P, comps, claimed: set) -> tuple[list, dict]:
    conns, fed = [], {}  # fed: (component, input) -> path of the connection feeding it
    for file, label, i, c in doc.get("_connections", []):
        path = f"{label}[{i}]"
        P.file_for(path, file)
        if isinstance(c, dict):
            for k in c:
                if k not in ("from", "to"):
                    P.add(f"{path}.{k}", "unknown key (a connection takes: from, to)", file=file)
            if "from" not in c or "to" not in c:
                P.add(path, "a connection needs 'from' (component.output) and 'to' (component.input)",
                      file=file)
                continue
            a, b, pa, pb = c["from"], c["to"], f"{path}.from", f"{path}.to"
        elif isinstance(c, list) and len(c) == 2:
            a, b, pa, pb = c[0], c[1], f"{path}[0]", f"{path}[1]"
        else:
            P.add(path, f"must be {{from: component.output, to: component.input}} or "
                        f"[component.output, component.input], got {short(c)}", file=file)
            continue
        ra = parse_ref(a, pa, P, comps, ("output",))
        rb = parse_ref(b, pb, P, comps, ("input",))
        if rb is not None:
            claimed.add((rb[0].name, rb[1].name))  # reported here if wrong, not again as unconnected
        if ra is None or rb is None:
            continue
        (ca, va), (cb, vb) = ra, rb
        if va.type != vb.type:
            P.add(path, f"type mismatch: {a} is {va.type}, {b} is {vb.type}")
            continue
        if va.type != "Real":
            P.add(path, f"{a} -> {b}: only Real connections are supported, these are {va.type}")
            continue
        if not itf.units_compatible(va.unit, ca.interface, vb.unit, cb.interface):
            P.add(path, f"unit mismatch: {a} is in {va.unit}, {b} is in {vb.unit}")
            continue
        key = (cb.name, vb.name)
        if key in fed:
            P.add(pb, f"{b} is already fed by {fed[key]}: an input takes one connection")
            continue
        if vb.name in cb.unconnected:
            P.add(pb, f"{b} is listed under components.{cb.name}.unconnected but is connected here")
            continue
        fed[key] = path
        conns.append(Connection(ca.name, va.name, cb.name, vb.name))
    return conns, fed


def parse_inputs(raw, where, P: Problems, comps, base, fed_by_connection, claimed=None, dir_for=None) -> dict:
    """The signals of ``raw`` (component.input -> signal); relative table files are read from
    ``dir_for(key path)`` (the folder of the file that names them), else from ``base``."""
    out = {}
    if raw is None:
        return out
    if not isinstance(raw, dict):
        P.add(where, "must be a mapping of component.input -> signal")
        return out
    for ref, spec in raw.items():
        path = f"{where}.{ref}"
        r = parse_ref(ref, path, P, comps, ("input",))
        if r is None:
            continue
        comp, v = r
        if claimed is not None:
            claimed.add((comp.name, v.name))
        if v.type != "Real":
            P.add(path, f"{ref} is {v.type}: only Real inputs take signals")
            continue
        key = (comp.name, v.name)
        if fed_by_connection is not None and key in fed_by_connection:
            P.add(path, f"{ref} is already fed by {fed_by_connection[key]}: an input takes a connection "
                        "or a signal, not both")
            continue
        if v.name in comp.unconnected:
            P.add(path, f"{ref} is listed under components.{comp.name}.unconnected but gets a signal here")
            continue
        problems: list = []
        sig = parse_signal(spec, path, dir_for(path) if dir_for is not None else base, problems)
        for p, m in problems:
            P.add(p, m)
        if sig is not None:
            out[key] = sig
    return out


def check_all_fed(comps, claimed, P: Problems):
    for comp in comps.values():
        for v in comp.interface.of("input"):
            key = (comp.name, v.name)
            if key not in claimed and v.name not in comp.unconnected:
                P.add(f"components.{comp.name}",
                      f"input {comp.name}.{v.name} is left unconnected: connect it, give it a signal under "
                      f"'inputs', or list it in components.{comp.name}.unconnected to keep its start value")
