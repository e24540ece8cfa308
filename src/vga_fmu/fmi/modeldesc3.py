"""Complete the FMI 3.0 model description that pythonfmu3 writes.

pythonfmu3 0.3.4 writes ``Float64``/``Boolean`` variables with their value
references (the same, 0-based and in declaration order, as the FMI 2.0 build),
causality, variability, description and start, and a ModelStructure with one
``Output`` and ``InitialUnknown`` per output. It writes no units, no ``min``/``max``,
no output ``dependencies`` (so a host must assume every output depends on every
input: no Gauss-Seidel order), no DefaultExperiment, and it rounds start values
to 16 significant digits (a double needs 17: a host that sets the start values
back would change the model). :func:`rewrite_xml` completes all of that from the
slave class's declared interface (:meth:`vga_fmu.fmi.slave.VgaSlave.interface`,
the same rows as the FMI 2.0 completion in :mod:`vga_fmu.fmi.modeldesc`), in the
FMI 3.0 element order (UnitDefinitions, TypeDefinitions, LogCategories,
DefaultExperiment, ModelVariables, ModelStructure). Standard library only.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from .modeldesc import format_real, content_token, stamp
from .units import base_unit_attributes

#: FMI 3.0 schema order of the model description's child elements
_ORDER = ("CoSimulation", "UnitDefinitions", "TypeDefinitions", "LogCategories", "DefaultExperiment",
          "ModelVariables", "ModelStructure", "Annotations")


def rewrite_xml(xml_text: bytes, slave_cls, content_digest: bytes = b"") -> bytes:
    """Return the completed FMI 3.0 modelDescription.xml for ``slave_cls``.

    ``content_digest``: a hash of every other file of the FMU; the ``instantiationToken`` is
    derived from it and from this model description (reproducible builds, as the FMI 2.0 guid).
    """
    from ..contract import built_claim
    from ..contract.interface import vendor_annotation

    root = ET.fromstring(xml_text)
    if root.get("fmiVersion") != "3.0":
        raise ValueError(f"{slave_cls.__name__}: not an FMI 3.0 model description "
                         f"(fmiVersion {root.get('fmiVersion')!r})")
    stamp(root)
    interface = slave_cls.interface()
    rows = {r["name"]: r for r in interface}
    variables = root.find("ModelVariables")
    vr_of = {}
    independent = [sv for sv in variables if sv.get("causality") == "independent"]
    if [sv.get("name") for sv in independent] != ["time"]:
        raise ValueError(f"{slave_cls.__name__}: expected the one independent variable time "
                         f"(vga_fmu.fmi.build3), found {[sv.get('name') for sv in independent]}")
    independent[0].set("unit", "s")
    for sv in variables:
        name = sv.get("name")
        if sv in independent:
            continue
        row = rows[name]
        vr_of[name] = sv.get("valueReference")
        if not sv.get("description"):
            raise ValueError(f"{slave_cls.__name__}.{name} has no description")
        if row["unit"] is not None:
            sv.set("unit", row["unit"])
        if row["limits"] is not None:
            sv.set("min", format_real(row["limits"][0]))
            sv.set("max", format_real(row["limits"][1]))
        if row["start"] is not None and sv.tag == "Float64":
            sv.set("start", format_real(row["start"]))  # the exact double, not 16 digits
    if len(vr_of) != len(rows):
        raise ValueError(f"{slave_cls.__name__}: the model description has {len(vr_of)} variables, "
                         f"the interface {len(rows)}")
    for tag in ("UnitDefinitions", "DefaultExperiment", "ModelStructure"):
        old = root.find(tag)
        if old is not None:
            root.remove(old)
    units = sorted({r["unit"] for r in interface if r["unit"] is not None} | {"s"})
    ud = ET.Element("UnitDefinitions")
    for u in units:
        ET.SubElement(ET.SubElement(ud, "Unit", name=u), "BaseUnit", base_unit_attributes(u))
    root.append(ud)
    default_step = getattr(slave_cls, "DEFAULT_STEP", None)
    if default_step:
        root.append(ET.Element("DefaultExperiment", startTime="0.0", stopTime="1.0",
                               stepSize=format_real(default_step)))
    ms = ET.Element("ModelStructure")
    outputs = [r for r in interface if r["causality"] == "output"]
    for r in outputs:
        deps = " ".join(vr_of[d] for d in r["dependencies"])
        # dependencies="" says: no direct feedthrough from any input
        ET.SubElement(ms, "Output", valueReference=vr_of[r["name"]], dependencies=deps)
    for r in outputs:
        ET.SubElement(ms, "InitialUnknown", valueReference=vr_of[r["name"]])
    root.append(ms)
    old = root.find("Annotations")
    if old is not None:
        root.remove(old)
    root.append(vendor_annotation(built_claim(slave_cls.__name__), fmi=3))  # the contract it claims
    root[:] = sorted(root, key=lambda el: _ORDER.index(el.tag))  # stable: variables keep their order
    ET.indent(root)
    root.set("instantiationToken", "{" + content_token(root, "instantiationToken", content_digest) + "}")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
