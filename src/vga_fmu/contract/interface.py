"""The interface checks: an FMU's model description against its contract.

Everything here reads ``modelDescription.xml`` (through fmpy and the XML
itself); nothing is loaded or run.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from ..checks import CheckResult

#: the tool name under which a build records the contract it claims (VendorAnnotations)
TOOL = "vga-fmu"


def claimed_contract(xml: bytes) -> dict | None:
    """The contract an FMU claims: ``{"name", "version", "interfaceHash"}`` from
    ``<VendorAnnotations><Tool name="vga-fmu"><Contract .../>`` (FMI 2.0) or
    ``<Annotations><Annotation type="vga-fmu"><Contract .../>`` (FMI 3.0), or None."""
    root = ET.fromstring(xml)
    tools = [t for t in root.findall("VendorAnnotations/Tool") if t.get("name") == TOOL]
    tools += [t for t in root.findall("Annotations/Annotation") if t.get("type") == TOOL]
    for tool in tools:
        el = tool.find("Contract")
        if el is not None:
            return dict(el.attrib)
    return None


def vendor_annotation(contract: dict, fmi: int = 2) -> ET.Element:
    """The element a build writes for ``contract`` (see :func:`claimed_contract`): FMI 2.0's
    ``<VendorAnnotations>``, or for ``fmi=3`` FMI 3.0's ``<Annotations>``."""
    if fmi == 3:
        va = ET.Element("Annotations")
        tool = ET.SubElement(va, "Annotation", type=TOOL)
    else:
        va = ET.Element("VendorAnnotations")
        tool = ET.SubElement(va, "Tool", name=TOOL)
    attrs = {"name": contract["modelName"], "version": contract["version"],
             "interfaceHash": contract["interface_hash"]}
    if contract.get("validated_step") is not None:
        attrs["validatedStep"] = repr(float(contract["validated_step"]))
    ET.SubElement(tool, "Contract", attrs)
    return va


def _num(x):
    return None if x is None else float(x)


def same_number(a: float, b: float) -> bool:
    """Equal to the 16 significant digits a model description may write (pythonfmu writes ``%.16g``)."""
    return a == b or abs(a - b) <= 1e-15 * abs(b)


def _start_allowed(value, rule, default):
    """None if ``value`` is an allowed start, else why not."""
    if rule is None:
        if isinstance(default, bool) or default is None:
            return None if value == default else f"start is {value!r}, the contract's is {default!r}"
        return None if value is not None and same_number(float(value), float(default)) else \
            f"start is {value!r}, the contract's is {default!r}"
    if value is None:
        return "no start value"
    v = float(value)
    if not math.isfinite(v):
        return f"start {v} is not finite"
    if rule == "positive" and not v > 0:
        return f"start {v} must be positive"
    if rule == "nonnegative" and not v >= 0:
        return f"start {v} must be >= 0"
    if isinstance(rule, list):
        lo, hi = rule
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            return f"start {v} is outside [{lo}, {hi}]"
    return None


def check_variable(fmu, spec: dict) -> CheckResult:
    """One contract variable against the FMU's: every property, named where it differs."""
    name = spec["name"]
    check = f"interface.variable.{name}"
    v = fmu.var.get(name)
    if v is None:
        near = [n for n, x in fmu.var.items() if x.causality == spec["causality"] and n not in ()]
        return CheckResult(check, "fail", "missing", "present",
                           f"{spec['causality']} {name} is missing (the FMU's {spec['causality']}s: "
                           f"{', '.join(near) or 'none'})")
    diffs = []
    for prop, got in (("type", v.type), ("causality", v.causality), ("variability", v.variability),
                      ("unit", v.unit if v.type == "Real" else None)):
        if got != spec[prop]:
            diffs.append(f"{prop} is {got!r}, the contract's {spec[prop]!r}")
    for prop in ("min", "max"):
        got = _num(getattr(v, prop, None)) if v.type == "Real" else None
        want = spec[prop]
        if (got is None) != (want is None) or (got is not None and got != want):
            diffs.append(f"{prop} is {got!r}, the contract's {want!r}"
                         + (" (the range is not declared)" if got is None else ""))
    if spec["causality"] != "output":
        why = _start_allowed(fmu.start(name), spec["start_rule"], spec["start"])
        if why:
            diffs.append(why)
    if spec["causality"] == "output":
        deps = {u.variable.name: u.dependencies for u in fmu.md.outputs}
        if name not in deps:
            diffs.append("not listed in ModelStructure/Outputs")
        else:
            got = deps[name]
            got = None if got is None else sorted(d.name for d in got)
            if got is None or got != sorted(spec["depends_on"]):
                diffs.append(f"depends on {got if got is not None else 'everything (no dependencies attribute)'}, "
                             f"the contract's {sorted(spec['depends_on'])}")
    if diffs:
        return CheckResult(check, "fail", "differs", "as the contract", f"{name}: " + "; ".join(diffs))
    note = ""
    if spec["causality"] == "parameter" and spec["start_rule"] is not None \
            and not same_number(fmu.start(name), spec["start"]):
        note = f"re-parameterised: start {fmu.start(name)!r} (default {spec['start']!r})"
    return CheckResult(check, "pass", "as the contract", "", note)


def check_interface(fmu, contract: dict) -> list[CheckResult]:
    """The interface checks of ``contract`` on the open FMU ``fmu`` (a :class:`~.host.FmuFile`)."""
    from fmpy.validation import validate_fmu

    res = []
    problems = validate_fmu(fmu.path)
    res.append(CheckResult("interface.fmi_validation", "pass" if not problems else "fail",
                           f"{len(problems)} problems", "0 (fmpy.validation.validate_fmu)",
                           "; ".join(map(str, problems[:3]))))
    cs = fmu.md.coSimulation
    for flag, want in contract["capabilities"].items():
        got = bool(getattr(cs, flag, False))
        res.append(CheckResult(f"interface.capability.{flag}", "pass" if got == want else "fail",
                               str(got).lower(), str(want).lower(),
                               "" if got == want else f"CoSimulation/@{flag} is {str(got).lower()}"))
    for spec in contract["variables"]:
        res.append(check_variable(fmu, spec))
    extra = [n for n, v in fmu.var.items() if n not in {s["name"] for s in contract["variables"]}
             and v.causality in ("input", "output", "parameter")]
    extra_in = [n for n in extra if fmu.var[n].causality == "input"]
    res.append(CheckResult("interface.no_extra_inputs", "pass" if not extra_in else "fail",
                           f"{len(extra_in)} extra inputs", "0",
                           (f"inputs not in the contract: {', '.join(extra_in)}" if extra_in else
                            (f"extra variables (allowed): {', '.join(extra)}" if extra else ""))))
    claim = claimed_contract(fmu.xml)
    if claim is None:
        res.append(CheckResult("interface.contract_version", "skip",
                               message="the FMU records no contract version (VendorAnnotations Tool vga-fmu)"))
    else:
        same = claim.get("version") == contract["version"] and claim.get("interfaceHash") == contract["interface_hash"]
        res.append(CheckResult("interface.contract_version", "pass" if same else "fail",
                               f"{claim.get('name')} {claim.get('version')}",
                               f"{contract['modelName']} {contract['version']}",
                               "" if same else f"the FMU claims contract version {claim.get('version')} "
                                               f"({claim.get('interfaceHash')}), this is {contract['version']} "
                                               f"({contract['interface_hash']}): rebuild it"))
        vs = claim.get("validatedStep")
        want = contract.get("validated_step")
        if vs is not None or want is not None:
            ok = vs is not None and want is not None and float(vs) == want
            res.append(CheckResult("interface.validated_step", "pass" if ok else "fail", f"{vs} s",
                                   f"{want} s", "" if ok else "the validated communication step differs"))
    return res
