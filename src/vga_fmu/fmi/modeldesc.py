"""Complete the model description that pythonfmu 0.7 writes.

pythonfmu writes no units, no ``ModelStructure/InitialUnknowns``, no output
dependencies and gives non-parameter Integer/Boolean variables an invalid
``continuous`` variability (../shared/notes/pythonfmu-fmpy.md). :func:`rewrite`
fixes all of that inside the built ``.fmu`` from the slave class's declared
interface, so that ``fmpy.validation.validate_fmu`` reports no problem.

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
        if not sv.get("description"):
            raise ValueError(f"{slave_cls.__name__}.{name} has no description")
        typ = sv[0]
        if row["unit"] is not None:
            typ.set("unit", row["unit"])
        if row["limits"] is not None:
            typ.set("min", format_real(row["limits"][0]))
            typ.set("max", format_real(row["limits"][1]))
        if typ.tag in ("Integer", "Boolean", "String") and sv.get("causality") != "parameter":
            sv.set("variability", "discrete")
    units = sorted({r["unit"] for r in rows.values() if r["unit"] is not None})
    ud = ET.Element("UnitDefinitions")
    for u in units:
        ET.SubElement(ET.SubElement(ud, "Unit", name=u), "BaseUnit", base_unit_attributes(u))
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
    :func:`rewrite_xml` (FMI 2.0); the FMI 3.0 build passes :func:`vga_fmu.fmi.modeldesc3.rewrite_xml`.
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
