"""SSP 1.0 export of a scenario: the system for third-party co-simulation masters.

:func:`export_ssp` writes a System Structure and Parameterization package
(SSP 1.0, Modelica Association): a zip holding

* ``SystemStructure.ssd``: one ``ssd:Component`` per scenario component (its
  FMU under ``resources/``, its Real inputs and outputs as connectors with
  units, the parameters it binds as parameter connectors), the scenario's
  connections, the units, and a ``DefaultExperiment`` over [0, stop_time] with
  Open Simulation Platform annotations: ``osp:FixedStepAlgorithm`` with the
  base step and, for a component with a step multiple m > 1, an
  ``osp:StepSizeHint`` of m times the base step;
* ``resources/<FMU>.fmu``: each FMU once (several components may share one);
* ``resources/<component>.ssv``: an ``ssv:ParameterSet`` per component with the
  scenario's parameter values and the start values of its constant inputs, bound by
  the component's one ``ssd:ParameterBinding``; every set carries the same name,
  :data:`PARAMETER_SET`;
* on the system, OpenModelica's annotation (``org.openmodelica``:
  ``oms:SimulationInformation/oms:FixedStepMaster`` with the base step), without
  which OMSimulator refuses the system.

How the masters read this (docs/vehicle-integration.md, section 8): SSP 1.0 applies
every binding of a component; libcosim's default parameter set is each component's
*first* binding and it also files each set under its name; Ecos applies no binding
unless ``init(parameter_set=NAME)`` names one set, by the ``ssv:ParameterSet`` name
across all components. One binding per component and one name for all sets make the
three agree: libcosim's default loading and Ecos's ``init(parameter_set="parameters")``
apply the same values. Ecos and OMSimulator match element names with their literal
prefixes (``ssd:``, ``ssc:``, ``ssv:``, ``oms:``), so the package uses exactly those.

The scenario's external inputs become part of the system:

* a constant signal is the input's start value in the component's ``.ssv``;
* a road signal (``iso8608``, ``bump``, ``pothole``, or a sum of one random road
  and one event at one speed) becomes a ``RoadProfile`` FMU component connected
  to the input: the same generator (:mod:`vga_fmu.vehicle.roadgen`) with the same
  parameters, so the third-party master sees the same road to rounding.
  Inputs fed by one road share one RoadProfile component.

What has no SSP form is refused with one message per problem
(:class:`SspExportError`): other signals (sine, step, table, ...), events.
Records, metrics and plots are the master's, not the system's: not exported.
The exchange algorithm is the reading master's: libcosim's fixed-step
algorithm is the master's ``osp-fixed-step`` (docs/scenarios.md, "Stepping").

:func:`check_ssp` checks a package structurally (every connection end, every
binding file and every bound name exists).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from .cosim.scenario import ProblemsError

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
OSP_ANNOTATION = "com.opensimulationplatform"
#: OMSimulator's annotation type: its SSD import takes the system's master from it
OMS_ANNOTATION = "org.openmodelica"
#: the name of every exported ssv:ParameterSet (Ecos: ``init(parameter_set=PARAMETER_SET)``)
PARAMETER_SET = "parameters"
#: OMSimulator's fixed-step master (its name in oms:FixedStepMaster/@description)
OMS_FIXED_STEP = "oms-ma"
SSD_NAME = "SystemStructure.ssd"
ROAD_FMU = "RoadProfile"
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

for _p, _u in NS.items():
    ET.register_namespace(_p, _u)


class SspExportError(ProblemsError):
    """A scenario that cannot be exported; ``problems`` holds one message per problem."""

    what = ": the scenario cannot be exported as SSP:"


@dataclass
class SspExport:
    """What :func:`export_ssp` wrote.

    Attributes
    ----------
    path : Path
        The .ssp file.
    components : dict
        SSD component name -> FMU file name under resources/.
    roads : dict
        "component.input" -> name of the RoadProfile component that feeds it.
    start_values : dict
        "component.input" -> constant start value written to the .ssv.
    notes : list of str
        What the package does not carry (records, metrics, the master's algorithm).
    """

    path: Path
    components: dict = field(default_factory=dict)
    roads: dict = field(default_factory=dict)
    start_values: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _fmt(x: float) -> str:
    return repr(float(x))


# --- what the scenario's signals become ------------------------------------------------------

def road_parameters(signal) -> dict | None:
    """RoadProfile parameters reproducing ``signal``, or None if it is no (exportable) road.

    A :class:`~vga_fmu.cosim.signals.Road`, or a sum of such terms holding at
    most one random road and one event, all at the same speed.
    """
    from .cosim.signals import Road, Sum

    terms = signal.terms if isinstance(signal, Sum) else [signal]
    if not terms or not all(isinstance(s, Road) for s in terms):
        return None
    if len({s.parameters["speed"] for s in terms}) != 1:
        return None
    if len({s.parameters.get("road_delay", 0.0) for s in terms}) != 1:
        return None
    rnd = [s for s in terms if s.kind == "iso8608"]
    ev = [s for s in terms if s.kind != "iso8608"]
    if len(rnd) > 1 or len(ev) > 1:
        return None
    params = {"speed": terms[0].parameters["speed"], "Gd_n0": 0.0, "event_height": 0.0,
              "road_delay": terms[0].parameters.get("road_delay", 0.0)}
    for s in rnd:
        params.update(s.parameters)
    for s in ev:
        params.update({k: v for k, v in s.parameters.items() if k.startswith("event_")})
    return params


def _plan(sc):
    """(road components, start values, problems) for the scenario's input signals."""
    from .cosim.signals import Constant

    problems = []
    roads: dict = {}  # frozen parameters -> (name, [(component, input)])
    start_values = {}
    for (cname, vname), sig in sc.inputs.items():
        where = f"{sc.source}: inputs.{cname}.{vname}"
        if isinstance(sig, Constant):
            start_values[(cname, vname)] = sig.value
            continue
        params = road_parameters(sig)
        if params is None:
            kind = getattr(sig, "kind", type(sig).__name__)
            problems.append(f"{where}: a '{kind}' signal has no SSP form: only constants (start values in "
                            "the .ssv) and road signals (iso8608, bump, pothole, or a sum of one random road "
                            "and one event at one speed: the RoadProfile FMU) can be exported")
            continue
        key = tuple(sorted(params.items()))
        roads.setdefault(key, (params, []))[1].append((cname, vname))
    for i, ev in enumerate(sc.events):
        problems.append(f"{sc.source}: events[{i}]: an event (at t = {ev.time:g} s) has no SSP form: SSP 1.0 "
                        "has no timed changes of parameters or signals; remove it to export")
    names = {}
    taken = set(sc.components)
    for n, (params, feeds) in enumerate(roads.values()):
        base = "road" if len(roads) == 1 else f"road_{feeds[0][0]}_{feeds[0][1]}"
        name, k = base, 2
        while name in taken:
            name, k = f"{base}{k}", k + 1
        taken.add(name)
        names[name] = (params, feeds)
    return names, start_values, problems


# --- writing -----------------------------------------------------------------------------------

def _unit_el(units_el, name: str, exps: tuple, done: set) -> None:
    if name in done or exps is None:
        return
    done.add(name)
    if len(exps) == 5:  # vga_fmu.fmi.units.BASE_UNITS: (kg, m, s, A, rad)
        kg, m, s, A, rad = exps
        exps = (kg, m, s, A, 0, 0, 0, rad, 1.0, 0.0)
    attrs = {b: str(int(e)) for b, e in zip(_BASE, exps[:8]) if e}
    if float(exps[8]) != 1.0:
        attrs["factor"] = _fmt(exps[8])
    if float(exps[9]) != 0.0:
        attrs["offset"] = _fmt(exps[9])
    u = ET.SubElement(units_el, _q("ssc", "Unit"), name=name)
    ET.SubElement(u, _q("ssc", "BaseUnit"), attrs)


_TYPE = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String"}


def _ssv(values: dict, iface) -> bytes:
    root = ET.Element(_q("ssv", "ParameterSet"), version="1.0", name=PARAMETER_SET)
    ps = ET.SubElement(root, _q("ssv", "Parameters"))
    for pname, value in values.items():
        typ = iface.variables[pname].type
        p = ET.SubElement(ps, _q("ssv", "Parameter"), name=pname)
        if typ == "Boolean":
            ET.SubElement(p, _q("ssv", "Boolean"), value="true" if value else "false")
        elif typ == "Integer":
            ET.SubElement(p, _q("ssv", "Integer"), value=str(int(value)))
        else:
            ET.SubElement(p, _q("ssv", "Real"), value=_fmt(value))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def export_ssp(scenario, out, *, overrides: dict | None = None, fmu_dir=None, build: bool = True,
               base_dir=None, progress=None) -> SspExport:
    """Write scenario ``scenario`` (a path, mapping or loaded Scenario) as an SSP 1.0 package at ``out``.

    Parameters
    ----------
    overrides : dict, optional
        As for :func:`vga_fmu.cosim.run_scenario` (e.g. ``{"simulation.stop_time": 1.0}``).
    fmu_dir : path, optional
        Folder of the contract FMUs (default ``./fmus``), (re)built there when missing or stale.
    progress : callable(str), optional
        Told of each FMU (re)built.

    The package is written to a temporary file beside ``out`` and moved into place:
    ``out`` holds a whole package or what it held before.

    Raises
    ------
    ScenarioError
        the scenario is malformed.
    SspExportError
        the scenario has parts without an SSP form (nothing written).
    """
    from .cosim.locate import locate_fmus
    from .cosim.interface import contract_interface
    from .cosim.scenario import Scenario, load_scenario
    from .fmi.build import build_all, default_out, is_stale

    if isinstance(scenario, Scenario):
        if overrides:
            raise ValueError("overrides need a scenario file or mapping, not a loaded Scenario")
        sc = scenario
    else:
        sc = load_scenario(scenario, overrides=overrides, base_dir=base_dir, outputs=False)
    roads, start_values, problems = _plan(sc)
    if problems:
        raise SspExportError(problems)
    out = Path(out)
    paths = locate_fmus(sc, fmu_dir, build=build, progress=progress)
    fmu_dir = Path(fmu_dir) if fmu_dir is not None else Path.cwd() / "fmus"
    # a road's RoadProfile is an FMI 3.0 build when every component it feeds runs as FMI 3.0 (fmi: 3)
    road_fmi = {name: 3 if all(getattr(sc.components[c], "fmi", 2) == 3 for c, _v in feeds) else 2
                for name, (_params, feeds) in roads.items()}
    road_paths = {}
    for version in sorted(set(road_fmi.values())):
        road_path = default_out(version, fmu_dir) / f"{ROAD_FMU}.fmu"
        if build and is_stale(road_path, ROAD_FMU, fmi=version):
            build_all(road_path.parent, [ROAD_FMU], progress=progress or (lambda _m: None), fmi=version)
        if not road_path.is_file():
            raise FileNotFoundError(f"no FMU file at {road_path}")
        road_paths[version] = road_path
    road_iface = contract_interface(ROAD_FMU) if roads else None

    # components: (name, interface, fmu file, parameter values, step multiple)
    comps = []
    for c in sc.components.values():
        values = dict(c.parameters)
        values.update({v: start_values[(c.name, v)] for (cn, v) in start_values if cn == c.name})
        comps.append((c.name, c.interface, Path(paths[c.name]), values, c.step_multiple))
    for name, (params, _feeds) in roads.items():
        comps.append((name, road_iface, road_paths[road_fmi[name]], dict(params), 1))
    # one resource per distinct FMU file
    res_names: dict = {}
    used = set()
    for _n, _i, path, _v, _m in comps:
        key = str(path.resolve())
        if key not in res_names:
            stem, k, fname = path.stem, 2, path.name
            while fname in used:
                fname, k = f"{stem}_{k}.fmu", k + 1
            used.add(fname)
            res_names[key] = fname

    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name=sc.name)
    if sc.description:
        root.set("description", sc.description)
    system = ET.SubElement(root, _q("ssd", "System"), name=sc.name)
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    units_used: dict = {}
    ssv_files = {}
    result = SspExport(out)
    for name, iface, path, values, mult in comps:
        fname = res_names[str(path.resolve())]
        result.components[name] = fname
        el = ET.SubElement(elements, _q("ssd", "Component"), name=name, type="application/x-fmu-sharedlibrary",
                           source=f"resources/{fname}")
        conns_el = ET.SubElement(el, _q("ssd", "Connectors"))
        listed = [v for v in iface.variables.values() if v.causality in ("input", "output")]
        listed += [iface.variables[p] for p in values if iface.variables[p].causality == "parameter"]
        for v in listed:
            if v.type not in _TYPE:
                continue
            ce = ET.SubElement(conns_el, _q("ssd", "Connector"), name=v.name, kind=v.causality)
            te = ET.SubElement(ce, _q("ssc", _TYPE[v.type]))
            if v.type == "Real" and v.unit:
                te.set("unit", v.unit)
                units_used.setdefault(v.unit, iface.base_units.get(v.unit))
        if values:
            ssv_name = f"{name}.ssv"
            ssv_files[ssv_name] = _ssv(values, iface)
            pb = ET.SubElement(el, _q("ssd", "ParameterBindings"))
            ET.SubElement(pb, _q("ssd", "ParameterBinding"), source=f"resources/{ssv_name}")
        if mult > 1:
            ann = ET.SubElement(ET.SubElement(el, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                                type=OSP_ANNOTATION)
            ET.SubElement(ann, _q("osp", "StepSizeHint"), value=_fmt(mult * sc.step))
    connections = ET.SubElement(system, _q("ssd", "Connections"))
    for c in sc.connections:
        ET.SubElement(connections, _q("ssd", "Connection"), startElement=c.src, startConnector=c.src_var,
                      endElement=c.dst, endConnector=c.dst_var)
    for name, (_params, feeds) in roads.items():
        for cname, vname in feeds:
            ET.SubElement(connections, _q("ssd", "Connection"), startElement=name, startConnector="z_r",
                          endElement=cname, endConnector=vname)
            result.roads[f"{cname}.{vname}"] = name
    _oms_annotation(system, sc.step)
    result.start_values = {f"{c}.{v}": x for (c, v), x in start_values.items()}
    if units_used:
        units_el = ET.SubElement(root, _q("ssd", "Units"))
        done: set = set()
        for u, exps in sorted(units_used.items()):
            _unit_el(units_el, u, exps, done)
    de = ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0", stopTime=_fmt(sc.stop_time))
    ann = ET.SubElement(ET.SubElement(de, _q("ssd", "Annotations")), _q("ssc", "Annotation"), type=OSP_ANNOTATION)
    ET.SubElement(ET.SubElement(ann, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                  baseStepSize=_fmt(sc.step))
    ET.indent(root)
    ssd = ET.tostring(root, encoding="UTF-8", xml_declaration=True)

    from .files import atomic_output

    # whole or not at all; a device, FIFO or folder at -o is refused, a full disk named
    with atomic_output(out) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr(SSD_NAME, ssd)
            for key, fname in res_names.items():
                z.write(key, f"resources/{fname}")
            for fname, data in ssv_files.items():
                z.writestr(f"resources/{fname}", data)
    result.notes = [
        f"algorithm: the reading master's; libcosim's and Ecos's fixed-step exchange is the vga-fmu "
        f"master's 'osp-fixed-step' (this scenario runs '{sc.algorithm}'); OMSimulator's {OMS_FIXED_STEP}: "
        "its own order",
        f"parameters: one binding per component, every set named {PARAMETER_SET!r}: libcosim applies them "
        f"by default, Ecos with init(parameter_set={PARAMETER_SET!r})",
        "not exported (the master's, not the system's): record, summary metrics, plots",
    ]
    if any(m > 1 for *_r, m in comps):
        result.notes.append("step multiples are osp:StepSizeHint annotations on their components: libcosim and "
                            "Ecos read them; OMSimulator 3.0 refuses a component with annotations")
    return result


def _oms_annotation(system, step: float) -> None:
    """OpenModelica's annotation on ``system``: a weakly coupled system under OMSimulator's
    fixed-step master at ``step`` (OMSimulator reads the system's kind from it and refuses a
    system without one: ``Unable to add System``)."""
    ann = ET.SubElement(ET.SubElement(system, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                        type=OMS_ANNOTATION)
    info = ET.SubElement(ET.SubElement(ann, _q("oms", "Annotations")), _q("oms", "SimulationInformation"))
    ET.SubElement(info, _q("oms", "FixedStepMaster"), description=OMS_FIXED_STEP, stepSize=_fmt(step),
                  relativeTolerance="0.0001")


# --- checking ----------------------------------------------------------------------------------

def check_ssp(path) -> list[str]:
    """Structural problems of the SSP package at ``path`` (an empty list: none found).

    Checks: SystemStructure.ssd parses; every component's FMU is in the package and
    declares each of the component's connectors with the same causality; every
    connection joins an output connector to an input connector of existing
    components; every parameter binding's .ssv is in the package, parses as an
    ssv:ParameterSet and names only parameters or inputs of the component's FMU.

    And what the masters need to read it alike (module docstring): the SSP namespaces
    under their literal prefixes (``ssd``, ``ssc``, ``ssv``, ``osp``, ``oms``); at most one
    parameter binding per component (libcosim's default set is the first); one
    ``ssv:ParameterSet`` name for all bindings (Ecos applies one named set); an
    ``osp:FixedStepAlgorithm`` (libcosim's base step) and OpenModelica's
    ``oms:FixedStepMaster`` with the same step (OMSimulator refuses the system without it).
    """
    import io

    from fmpy import read_model_description

    problems = []
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        if SSD_NAME not in names:
            return [f"{path}: no {SSD_NAME}"]
        try:
            root = ET.fromstring(z.read(SSD_NAME))
        except ET.ParseError as e:
            return [f"{SSD_NAME}: does not parse: {e}"]
        system = root.find("ssd:System", NS)
        if system is None:
            return [f"{SSD_NAME}: no ssd:System"]
        problems += _prefix_problems(z.read(SSD_NAME), SSD_NAME)
        set_names = {}  # ssv:ParameterSet name -> components
        connectors = {}  # component -> {connector: kind}
        for comp in system.findall("ssd:Elements/ssd:Component", NS):
            cname, src = comp.get("name"), comp.get("source", "")
            if src not in names:
                problems.append(f"component {cname}: source {src!r} is not in the package")
                continue
            md = read_model_description(io.BytesIO(z.read(src)), validate=False)
            fmu_vars = {v.name: v for v in md.modelVariables}
            kinds = {}
            for con in comp.findall("ssd:Connectors/ssd:Connector", NS):
                n, kind = con.get("name"), con.get("kind")
                kinds[n] = kind
                v = fmu_vars.get(n)
                if v is None:
                    problems.append(f"component {cname}: connector {n!r} is not a variable of {src}")
                elif v.causality != kind:
                    problems.append(f"component {cname}: connector {n!r} is {kind} but a {v.causality} in {src}")
            connectors[cname] = kinds
            bindings = comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)
            if len(bindings) > 1:
                problems.append(f"component {cname}: {len(bindings)} parameter bindings: libcosim's default "
                                "parameter set applies only the first; bind one")
            for pb in bindings:
                ssv = pb.get("source")
                if ssv is None:  # inline: ssd:ParameterValues/ssv:ParameterSet
                    ssv = f"{SSD_NAME} (component {cname}, inline)"
                    ps = pb.find("ssd:ParameterValues/ssv:ParameterSet", NS)
                    if ps is None:
                        problems.append(f"component {cname}: a parameter binding without source or "
                                        "ssd:ParameterValues/ssv:ParameterSet")
                        continue
                elif ssv not in names:
                    problems.append(f"component {cname}: parameter binding {ssv!r} is not in the package")
                    continue
                else:
                    data = z.read(ssv)
                    try:
                        ps = ET.fromstring(data)
                    except ET.ParseError as e:
                        problems.append(f"{ssv}: does not parse: {e}")
                        continue
                    problems += _prefix_problems(data, ssv)
                if ps.tag != _q("ssv", "ParameterSet"):
                    problems.append(f"{ssv}: is not an ssv:ParameterSet")
                set_names.setdefault(ps.get("name"), []).append(cname)
                for p in ps.findall("ssv:Parameters/ssv:Parameter", NS):
                    v = fmu_vars.get(p.get("name"))
                    if v is None or v.causality not in ("parameter", "input"):
                        problems.append(f"{ssv}: {p.get('name')!r} is not a parameter or input of {src}")
        for i, con in enumerate(system.findall("ssd:Connections/ssd:Connection", NS)):
            for end, want in (("start", "output"), ("end", "input")):
                el, cn = con.get(f"{end}Element"), con.get(f"{end}Connector")
                if el not in connectors:
                    problems.append(f"connection {i}: {end}Element {el!r} is not a component")
                elif cn not in connectors[el]:
                    problems.append(f"connection {i}: {el} has no connector {cn!r}")
                elif connectors[el][cn] != want:
                    problems.append(f"connection {i}: {el}.{cn} is {connectors[el][cn]}, not an {want}")
        if len(set_names) > 1:
            listing = "; ".join(f"{n!r}: {', '.join(cs)}" for n, cs in sorted(set_names.items(), key=str))
            problems.append(f"{len(set_names)} parameter set names ({listing}): Ecos applies only the one set "
                            "that init(parameter_set=NAME) names (none by default); name every set alike")
        de = root.find("ssd:DefaultExperiment", NS)
        osp = None if de is None else de.find(".//osp:FixedStepAlgorithm", NS)
        if osp is None:
            problems.append(f"{SSD_NAME}: no DefaultExperiment with an osp:FixedStepAlgorithm")
        oms = None
        for ann in system.findall("ssd:Annotations/ssc:Annotation", NS):
            if ann.get("type") == OMS_ANNOTATION:
                oms = ann.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
        if oms is None or not oms.get("description"):
            problems.append(f"{SSD_NAME}: the system has no {OMS_ANNOTATION!r} annotation with an "
                            "oms:SimulationInformation/oms:FixedStepMaster: OMSimulator refuses it "
                            "('Unable to add System')")
        elif osp is not None and oms.get("stepSize") != osp.get("baseStepSize"):
            problems.append(f"{SSD_NAME}: oms:FixedStepMaster stepSize {oms.get('stepSize')} is not the "
                            f"osp:FixedStepAlgorithm baseStepSize {osp.get('baseStepSize')}")
    return problems


def _prefix_problems(data: bytes, where: str) -> list[str]:
    """The SSP namespaces of ``data`` bound to other prefixes than :data:`NS`'s (Ecos and OMSimulator
    match element names with their literal prefixes, as pugixml reads them)."""
    import io

    want = {uri: prefix for prefix, uri in NS.items()}
    out = []
    for _event, (prefix, uri) in ET.iterparse(io.BytesIO(data), events=("start-ns",)):
        if uri in want and prefix != want[uri]:
            out.append(f"{where}: namespace {uri} has prefix {prefix!r}, not {want[uri]!r} (Ecos and "
                       "OMSimulator read the literal prefixes)")
    return out
