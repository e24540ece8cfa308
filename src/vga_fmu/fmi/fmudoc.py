"""``documentation/index.html`` of each FMU (FMI 2.0, section 2.2.1: the FMU's documentation entry point).

Generated at build time from the completed ``modelDescription.xml`` (so every variable appears with
the unit, range, start and description the FMU declares) and the slave class (its docstring, its
default and validated communication steps): what the FMU is, its variables, the step it is
validated for, and how to cite the paper. :func:`add_documentation` is the build's hook
(:func:`vga_fmu.fmi.build.build_one`).
"""

from __future__ import annotations

import html
import inspect
import os
import re
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .modeldesc import zip_entry, source_date_epoch

DOC_PATH = "documentation/index.html"

CITATION = ("W. J. E. Evers, A. C. M. van der Knaap, I. J. M. Besselink and H. Nijmeijer, \"Modeling, analysis "
            "and control of a variable geometry actuator\", in Proc. IEEE Intelligent Vehicles Symposium (IV'08), "
            "Eindhoven, The Netherlands, 4-6 June 2008, pp. 251-256, doi:10.1109/IVS.2008.4621197.")
BIBTEX = """@inproceedings{evers2008vga,
  author    = {Evers, W. J. E. and van der Knaap, A. C. M. and Besselink, I. J. M. and Nijmeijer, H.},
  title     = {Modeling, analysis and control of a variable geometry actuator},
  booktitle = {Proceedings of the IEEE Intelligent Vehicles Symposium (IV'08)},
  address   = {Eindhoven, The Netherlands},
  pages     = {251--256},
  year      = {2008},
  doi       = {10.1109/IVS.2008.4621197}
}"""

# laid out for 800 to 1920 px: the table fills the width, the description column keeps a readable
# width and long names and numbers wrap inside their cells, so nothing overflows the page
_CSS = ("body{font-family:system-ui,Helvetica,Arial,sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;"
        "color:#222;line-height:1.4}table{border-collapse:collapse;width:100%}"
        "td,th{border:1px solid #ccc;padding:.2em .4em;text-align:left;vertical-align:top;"
        "overflow-wrap:break-word}th{background:#f2f2f2}td.d{min-width:11em}"
        "td.u,td.s{white-space:nowrap}td.r{min-width:6em}td.k{font-size:90%;color:#444}"
        "code{overflow-wrap:anywhere}pre{background:#f6f6f6;padding:.6em;white-space:pre-wrap;"
        "overflow-wrap:anywhere}")


def _num(text: str) -> str:
    """A declared number with at most 6 significant digits (0.785398 for pi/4), other text as it is."""
    try:
        x = float(text)
    except (TypeError, ValueError):
        return "" if text is None else str(text)
    return f"{x:.6g}"


def _range(v: dict) -> str:
    lo, hi = _num(v["min"]), _num(v["max"])
    if not lo and not hi:
        return ""
    return f"{lo or '-inf'} to {hi or 'inf'}"


def _what_it_is(slave_cls, description: str) -> str:
    """The FMU script's module docstring as HTML paragraphs, without its first line (a title) and
    without paragraphs that repeat the description shown above it; indented blocks stay <pre>."""
    mod = sys.modules.get(slave_cls.__module__)
    doc = inspect.cleandoc(getattr(mod, "__doc__", None) or "")
    paras = [p for p in re.split(r"\n\s*\n", doc)[1:] if p.strip()]
    out = []
    for p in paras:
        if p.strip() == description.strip():
            continue
        if all(line.startswith("    ") for line in p.splitlines() if line.strip()):
            out.append(f"<pre>{_e(inspect.cleandoc(p))}</pre>")
        else:
            text = _e(" ".join(line.strip() for line in p.splitlines()))
            text = re.sub(r"(?::\w+:`~?|``)([^`]+)`+", r"<code>\1</code>", text)  # ``x``, :class:`x`
            out.append(f"<p>{text}</p>")
    return "\n".join(out)


def _e(x) -> str:
    return html.escape("" if x is None else str(x))


def _variables(root) -> list[dict]:
    out = []
    for sv in root.iter("ScalarVariable"):
        typ = next(iter(sv), None)
        a = typ.attrib if typ is not None else {}
        out.append({"name": sv.get("name"), "causality": sv.get("causality", "local"),
                    "variability": sv.get("variability", "continuous"),
                    "type": typ.tag if typ is not None else "", "unit": a.get("unit", ""),
                    "start": a.get("start", ""), "min": a.get("min", ""), "max": a.get("max", ""),
                    "description": sv.get("description", "")})
    order = {"input": 0, "output": 1, "parameter": 2, "calculatedParameter": 3, "local": 4}
    return sorted(out, key=lambda v: (order.get(v["causality"], 5), v["name"]))


def render(model_description: bytes, slave_cls) -> str:
    """The HTML page for the FMU whose (completed) modelDescription.xml is ``model_description``."""
    root = ET.fromstring(model_description)
    name = root.get("modelName") or slave_cls.__name__
    de = root.find("DefaultExperiment")
    default_step = de.get("stepSize") if de is not None else None
    h_val = getattr(slave_cls, "H_VALIDATED", None)
    step_text = (f"Validated for communication steps up to {h_val:g} s against a fine reference; a longer "
                 f"step runs but logs one warning (logStatusWarning) per instance." if h_val else
                 "The FMU declares no communication-step limit (it warns about none).")
    if default_step:
        step_text += f" Default experiment step: {default_step} s."
    rows = "\n".join(
        f"<tr><td class=\"n\">{_e(v['name'])}</td><td class=\"k\">{_e(v['causality'])}<br>{_e(v['variability'])}"
        f"<br>{_e(v['type'])}</td><td class=\"u\">{_e(v['unit'])}</td><td class=\"s\">{_e(_num(v['start']))}</td>"
        f"<td class=\"r\">{_e(_range(v))}</td><td class=\"d\">{_e(v['description'])}</td></tr>"
        for v in _variables(root))
    description = root.get("description") or ""
    what = _what_it_is(slave_cls, description)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{_e(name)}: vga-fmu FMU</title><style>{_CSS}</style></head>
<body>
<h1>{_e(name)}</h1>
<p>{_e(description)}</p>
<p>FMI {_e(root.get("fmiVersion"))} co-simulation FMU of the vga-fmu suite, generated by {_e(root.get("generationTool"))};
build id (GUID) <code>{_e(root.get("guid"))}</code>.
It bundles the vga_fmu Python sources it runs (compiled per-step modules where the host's Python matches) and
needs a Python interpreter on the host (pythonfmu).</p>
{"<h2>What it is</h2>" + chr(10) + what if what else ""}
<h2>Communication step</h2>
<p>{_e(step_text)}</p>
<h2>Variables</h2>
<p>SI units throughout; the range is the declared min to max (an input outside its range, or NaN, is
refused with an error status and a logged reason); kind: causality, variability and type; numbers to 6
significant digits.</p>
<table><thead><tr><th>name</th><th>kind</th><th>unit</th><th>start</th><th>range</th>
<th>description</th></tr></thead><tbody>
{rows}
</tbody></table>
<h2>How to cite</h2>
<p>{_e(CITATION)}</p>
<pre>{_e(BIBTEX)}</pre>
</body></html>
"""


def add_documentation(fmu_path, slave_cls) -> None:
    """Add ``documentation/index.html`` to the FMU at ``fmu_path`` (rewritten whole, then moved in)."""
    fmu_path = Path(fmu_path)
    with zipfile.ZipFile(fmu_path) as z:
        page = render(z.read("modelDescription.xml"), slave_cls)
        fd, tmp = tempfile.mkstemp(prefix=f".{fmu_path.name}.", suffix=".tmp", dir=fmu_path.parent)
        os.close(fd)
        try:
            with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as out:
                for info in z.infolist():
                    if info.filename != DOC_PATH:
                        out.writestr(info, z.read(info.filename))
                out.writestr(zip_entry(DOC_PATH, source_date_epoch()), page)  # fixed time: reproducible builds
        except BaseException:
            os.remove(tmp)
            raise
    shutil.move(tmp, fmu_path)
