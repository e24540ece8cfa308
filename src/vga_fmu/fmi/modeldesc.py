"""Complete the model descriptions that pythonfmu 0.7 (FMI 2.0) and pythonfmu3 (FMI 3.0) write.

pythonfmu writes no units, no ``ModelStructure/InitialUnknowns``, no output
dependencies and gives non-parameter Integer/Boolean variables an invalid
``continuous`` variability (../shared/notes/pythonfmu-fmpy.md). :func:`rewrite`
fixes all of that inside the built ``.fmu`` from the slave class's declared
interface (:func:`rewrite_xml`), so that ``fmpy.validation.validate_fmu`` reports no problem.

pythonfmu3 0.3.4 writes ``Float64``/``Boolean`` variables with their value
references (the same, 0-based and in declaration order, as the FMI 2.0 build),
causality, variability, description and start, and a ModelStructure with one
``Output`` and ``InitialUnknown`` per output. It writes no units, no ``min``/``max``,
no output ``dependencies`` (so a host must assume every output depends on every
input: no Gauss-Seidel order), no DefaultExperiment, and it rounds start values
to 16 significant digits (a double needs 17: a host that sets the start values
back would change the model). :func:`rewrite_xml3` completes all of that from the
same declared interface (:meth:`vga_fmu.fmi.slave.VgaSlave.interface`) in the
FMI 3.0 element order (UnitDefinitions, TypeDefinitions, LogCategories,
DefaultExperiment, ModelVariables, ModelStructure).

It also makes the build reproducible and identifiable (docs/contract.md,
"Reproducible builds"): the same sources give the same bytes. The ``guid`` is
derived from the FMU's content (not pythonfmu's time-based UUID),
``generationDateAndTime`` is ``SOURCE_DATE_EPOCH`` if that is set and omitted
otherwise, every archive entry gets that time (or 1980-01-01, the zip epoch),
sorted names and fixed permissions, ``version`` is the package version, and
``<VendorAnnotations><Tool name="vga-fmu"><Contract .../>`` records the
published contract the FMU claims (:mod:`vga_fmu.contract`).
Standard library only.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import time
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .units import base_unit_attributes


def format_real(x: float) -> str:
    return repr(float(x))


def source_date_epoch() -> int | None:
    """``SOURCE_DATE_EPOCH`` (seconds since 1970, reproducible-builds.org), or None if unset."""
    value = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if not value:
        return None
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"SOURCE_DATE_EPOCH must be an integer number of seconds, not {value!r}") from None


def complete_variable(sv, el, row: dict, slave_cls) -> None:
    """Give the variable element ``el`` (FMI 2.0: the type child of ``sv``; FMI 3.0: ``sv`` itself) the
    unit and range of its interface row ``row``; refuse a variable ``sv`` without a description."""
    if not sv.get("description"):
        raise ValueError(f"{slave_cls.__name__}.{row['name']} has no description")
    if row["unit"] is not None:
        el.set("unit", row["unit"])
    if row["limits"] is not None:
        el.set("min", format_real(row["limits"][0]))
        el.set("max", format_real(row["limits"][1]))


def unit_definitions(units) -> ET.Element:
    """The ``UnitDefinitions`` element of the units ``units`` (None ignored), sorted by name."""
    ud = ET.Element("UnitDefinitions")
    for u in sorted({u for u in units if u is not None}):
        ET.SubElement(ET.SubElement(ud, "Unit", name=u), "BaseUnit", base_unit_attributes(u))
    return ud


def rewrite_xml(xml_text: bytes, slave_cls, content_digest: bytes = b"") -> bytes:
    """Return the completed modelDescription.xml for ``slave_cls``.

    ``content_digest``: a hash of every other file of the FMU; the ``guid`` is
    derived from it and from this model description.
    """
    from ..contract import built_claim
    from ..contract.interface import vendor_annotation

    root = ET.fromstring(xml_text)
    stamp(root)
    rows = {r["name"]: r for r in slave_cls.interface()}
    variables = root.find("ModelVariables")
    svs = list(variables)
    index = {}
    for k, sv in enumerate(svs, start=1):
        name = sv.get("name")
        index[name] = k
        row = rows[name]
        typ = sv[0]
        complete_variable(sv, typ, row, slave_cls)
        if typ.tag in ("Integer", "Boolean", "String") and sv.get("causality") != "parameter":
            sv.set("variability", "discrete")
    ud = unit_definitions(r["unit"] for r in rows.values())
    # UnitDefinitions go right after CoSimulation (FMI 2.0 schema order)
    pos = list(root).index(root.find("CoSimulation")) + 1
    root.insert(pos, ud)
    default_step = getattr(slave_cls, "DEFAULT_STEP", None)
    if default_step and root.find("DefaultExperiment") is None:
        root.insert(list(root).index(variables),
                    ET.Element("DefaultExperiment", startTime="0.0", stopTime="1.0",
                               stepSize=format_real(default_step)))
    # VendorAnnotations go right before ModelVariables (after DefaultExperiment)
    root.insert(list(root).index(variables), vendor_annotation(built_claim(slave_cls.__name__)))
    old = root.find("ModelStructure")
    if old is not None:
        root.remove(old)
    ms = ET.SubElement(root, "ModelStructure")
    outputs = [r for r in slave_cls.interface() if r["causality"] == "output"]
    if outputs:
        out_el = ET.SubElement(ms, "Outputs")
        for r in outputs:
            deps = " ".join(str(index[d]) for d in r["dependencies"])
            ET.SubElement(out_el, "Unknown", index=str(index[r["name"]]), dependencies=deps)
        init_el = ET.SubElement(ms, "InitialUnknowns")
        for r in outputs:
            ET.SubElement(init_el, "Unknown", index=str(index[r["name"]]))
    ET.indent(root)
    root.set("guid", content_token(root, "guid", content_digest))
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


#: FMI 3.0 schema order of the model description's child elements
_ORDER = ("CoSimulation", "UnitDefinitions", "TypeDefinitions", "LogCategories", "DefaultExperiment",
          "ModelVariables", "ModelStructure", "Annotations")


def rewrite_xml3(xml_text: bytes, slave_cls, content_digest: bytes = b"") -> bytes:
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
                         f"(vga_fmu.fmi.build, FMI 3.0), found {[sv.get('name') for sv in independent]}")
    independent[0].set("unit", "s")
    for sv in variables:
        name = sv.get("name")
        if sv in independent:
            continue
        row = rows[name]
        vr_of[name] = sv.get("valueReference")
        complete_variable(sv, sv, row, slave_cls)
        if row["start"] is not None and sv.tag == "Float64":
            sv.set("start", format_real(row["start"]))  # the exact double, not 16 digits
    if len(vr_of) != len(rows):
        raise ValueError(f"{slave_cls.__name__}: the model description has {len(vr_of)} variables, "
                         f"the interface {len(rows)}")
    for tag in ("UnitDefinitions", "DefaultExperiment", "ModelStructure"):
        old = root.find(tag)
        if old is not None:
            root.remove(old)
    root.append(unit_definitions([r["unit"] for r in interface] + ["s"]))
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


def stamp(root) -> None:
    """The build's identity on a model description: ``version`` the package version, and
    ``generationDateAndTime`` only from ``SOURCE_DATE_EPOCH`` (reproducible builds)."""
    from .. import __version__

    root.set("version", __version__)
    epoch = source_date_epoch()
    if epoch is None:
        root.attrib.pop("generationDateAndTime", None)
    else:
        root.set("generationDateAndTime", time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(epoch)))


def content_token(root, attribute: str, content_digest: bytes) -> str:
    """A name-based UUID of the FMU's content: the other files' digest and this model description
    with ``attribute`` (the FMI 2.0 ``guid``, the FMI 3.0 ``instantiationToken``) empty."""
    root.set(attribute, "")
    h = hashlib.sha256(content_digest + ET.tostring(root, encoding="UTF-8")).hexdigest()
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"urn:vga-fmu:sha256:{h}"))


def zip_entry(name: str, epoch: int | None) -> zipfile.ZipInfo:
    """A zip entry with fixed time (``SOURCE_DATE_EPOCH`` or 1980-01-01) and mode (0644)."""
    stamp = time.gmtime(max(epoch, 315532800))[:6] if epoch is not None else (1980, 1, 1, 0, 0, 0)
    info = zipfile.ZipInfo(name, date_time=stamp)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o100644 << 16
    info.create_system = 3  # unix: the mode above is read by unzip
    return info


def rewrite(fmu_path: str | os.PathLike, slave_cls, xml_rewriter=None) -> None:
    """Rewrite modelDescription.xml inside ``fmu_path`` in place (atomically), reproducibly.

    ``xml_rewriter(xml, slave_cls, content_digest)``: the completion to apply, default
    :func:`rewrite_xml` (FMI 2.0); the FMI 3.0 build passes :func:`rewrite_xml3`.
    """
    xml_rewriter = xml_rewriter or rewrite_xml
    fmu_path = Path(fmu_path)
    fd, tmp = tempfile.mkstemp(suffix=".fmu", dir=fmu_path.parent)
    os.close(fd)
    epoch = source_date_epoch()
    try:
        with zipfile.ZipFile(fmu_path) as zin:
            files = {i.filename: zin.read(i.filename) for i in zin.infolist() if not i.is_dir()}
        digest = hashlib.sha256()
        for name in sorted(files):
            if name != "modelDescription.xml":
                digest.update(name.encode() + b"\0" + hashlib.sha256(files[name]).digest())
        files["modelDescription.xml"] = xml_rewriter(files["modelDescription.xml"], slave_cls, digest.digest())
        with zipfile.ZipFile(tmp, "w") as zout:
            for name in sorted(files):
                zout.writestr(zip_entry(name, epoch), files[name], compresslevel=6)
        shutil.move(tmp, fmu_path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
