"""Check results as a CI tool reports them: one line each, a summary, an exit status, JUnit XML.

``vga-fmu check`` (an FMU against its contract), ``vga-fmu test`` (scenarios with
expectations) and ``vga-fmu run`` (a scenario's ``expect:`` section) all report
through this module, so they print the same way and write the same JUnit.

A :class:`CheckResult` is one check: its name, its status (``pass``, ``fail``,
``error`` when the check itself could not be carried out, ``skip`` with the reason
in ``message``), what was measured and the bound it was held to.
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

STATUSES = ("pass", "fail", "error", "skip")

#: exit status when every check passed (or was skipped), when one failed or errored,
#: and when the object could not be checked at all (not an FMU, unknown contract)
EXIT_PASS, EXIT_FAIL, EXIT_UNCHECKABLE = 0, 1, 2


@dataclass(frozen=True)
class CheckResult:
    """One check.

    Parameters
    ----------
    name : str
        Stable id of the check, dotted by group (``interface.unit.F_act``,
        ``behaviour.static_hold``, ``expect.rms_force_error``).
    status : str
        One of :data:`STATUSES`.
    value : str
        What was measured, as text with its unit (``"8.08 N"``); empty where
        nothing is measured.
    bound : str
        What it was held to (``"<= 10 N"``).
    message : str
        Why it failed, errored or was skipped, naming the variable or property;
        for a pass, optionally the reason for the bound.
    seconds : float
        Wall time of the check.
    """

    name: str
    status: str
    value: str = ""
    bound: str = ""
    message: str = ""
    seconds: float = 0.0

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"check status must be one of {STATUSES}, not {self.status!r}")

    @property
    def ok(self) -> bool:
        return self.status in ("pass", "skip")


def format_value(x: float, unit: str = "", digits: int = 6) -> str:
    """A measured number as text: ``6`` significant digits, then the unit."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return f"{x}{' ' + unit if unit else ''}"
    text = "nan" if math.isnan(x) else f"{x:.{digits}g}"
    return f"{text} {unit}".rstrip()


def format_line(r: CheckResult) -> str:
    """``PASS  name  value (bound)  message`` on one line."""
    parts = [f"{r.status.upper():5s}", r.name]
    if r.value or r.bound:
        parts.append(f"{r.value or '-'}" + (f" (bound {r.bound})" if r.bound else ""))
    if r.message:
        parts.append(r.message)
    return "  ".join(parts)


def counts(results: Iterable[CheckResult]) -> dict:
    c = {s: 0 for s in STATUSES}
    for r in results:
        c[r.status] += 1
    return c


def summary_line(results: Sequence[CheckResult], seconds: float | None = None) -> str:
    """``12 passed, 1 failed, 0 errors, 2 skipped in 3.1 s``, the closing line a CI log shows."""
    c = counts(results)
    line = f"{c['pass']} passed, {c['fail']} failed, {c['error']} errors, {c['skip']} skipped"
    if seconds is not None:
        line += f" in {seconds:.1f} s"
    return line


def exit_status(results: Iterable[CheckResult]) -> int:
    """:data:`EXIT_PASS` if every check passed or was skipped, else :data:`EXIT_FAIL`."""
    return EXIT_PASS if all(r.ok for r in results) else EXIT_FAIL


#: the characters XML 1.0 forbids (section 2.2: C0 controls but tab, newline and carriage return; the
#: surrogates; U+FFFE and U+FFFF); no XML parser reads a document that holds one
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_text(text) -> str:
    """``text`` with each character XML 1.0 forbids written as its escape (a form feed as ``\\x0c``,
    ESC as ``\\x1b``): a reason or a file name holding one still gives a JUnit file a CI reads."""
    return _NOT_XML.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100
                        else f"\\u{ord(m.group()):04x}", str(text))


def output_file_problem(path) -> str | None:
    """Why ``path`` cannot take a report written whole (a folder, a device such as /dev/null or /dev/full,
    a FIFO: a rename over it would replace the node), or None. Checked before the work starts."""
    from .files import OutputFileError, check_output_file

    p = Path(path)
    try:
        check_output_file(p)  # a device, FIFO or socket: named by its kind, never replaced
    except OutputFileError as e:
        return str(e)
    parent = p.parent if str(p.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        return f"{path}: {parent} is not a folder"
    return None


def junit_xml(suites: Sequence[tuple[str, Sequence[CheckResult]]], seconds: float | None = None) -> bytes:
    """JUnit XML (the schema GitHub Actions and GitLab CI read) for ``(suite name, results)`` pairs
    (or ``(suite name, results, seconds)``: the suite's wall time, as printed).

    A ``fail`` becomes ``<failure>``, an ``error`` ``<error>``, a ``skip`` ``<skipped>``;
    the measured value and the bound are in the message and in ``<system-out>``. Every text goes
    through :func:`xml_text`. ``seconds``: the whole run's wall time for the root's ``time`` (the
    time a command prints; default: the sum of the checks' times).
    """
    root = ET.Element("testsuites")
    total = {s: 0 for s in STATUSES}
    total_time = 0.0
    for suite_name, results, *wall in suites:
        c = counts(results)
        t = wall[0] if wall else sum(r.seconds for r in results)
        for k in total:
            total[k] += c[k]
        total_time += t
        suite_name = xml_text(suite_name)
        s = ET.SubElement(root, "testsuite", name=suite_name, tests=str(len(results)),
                          failures=str(c["fail"]), errors=str(c["error"]), skipped=str(c["skip"]),
                          time=f"{t:.3f}")
        for r in results:
            case = ET.SubElement(s, "testcase", name=xml_text(r.name), classname=suite_name,
                                 time=f"{r.seconds:.3f}")
            detail, message = xml_text(format_line(r)), xml_text(r.message)
            if r.status == "fail":
                ET.SubElement(case, "failure", message=message or detail, type="contract").text = detail
            elif r.status == "error":
                ET.SubElement(case, "error", message=message or detail, type="error").text = detail
            elif r.status == "skip":
                ET.SubElement(case, "skipped", message=message)
            ET.SubElement(case, "system-out").text = detail
    root.set("tests", str(sum(total.values())))
    root.set("failures", str(total["fail"]))
    root.set("errors", str(total["error"]))
    root.set("skipped", str(total["skip"]))
    root.set("time", f"{total_time if seconds is None else seconds:.3f}")
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def write_junit(path, suites: Sequence[tuple[str, Sequence[CheckResult]]], seconds: float | None = None) -> Path:
    """Write :func:`junit_xml` to ``path``, whole or not at all (the shared atomic write: a folder, device
    or FIFO at ``path`` and a full disk raise :class:`vga_fmu.files.OutputFileError` naming ``path``)."""
    from .files import write_bytes_atomic

    return write_bytes_atomic(Path(path), junit_xml(suites, seconds))
