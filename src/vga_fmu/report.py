"""One self-contained ``report.html`` per result folder (run, sweep, ``vga-fmu paper``).

The report is built only from the files in the folder (``summary.json``, the CSV tables, the
PNGs), so ``vga-fmu report RESULT_DIR`` regenerates the same page a run wrote. It holds a
summary table with units, the expectations with pass/fail where ``summary.json`` has them, the
plots embedded as base64 PNG (no file or network access when read: it opens offline in any
browser) and the provenance: package version, git revision, per-step code path (compiled or pure
Python), the FMUs' build ids (GUIDs), the scenario file and its overrides. It is written whole
or not at all (:func:`vga_fmu.files.write_text_atomic`).

Entry points: :func:`write_run_report`, :func:`write_sweep_report`, :func:`write_paper_report`,
:func:`write_report` (tells which from the folder), the ``report`` subcommand's
(:mod:`vga_fmu.cli.report`).
"""

from __future__ import annotations

import base64
import datetime as _dt
import functools
import html
import json
import math
import os
import re
import subprocess
import zipfile
from pathlib import Path

REPORT = "report.html"

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:2em auto;max-width:1200px;
padding:0 1em;color:#222;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left;
vertical-align:top}th{background:#f2f2f2}td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.pass td.status{color:#1a7f37;font-weight:bold}tr.fail td.status,tr.error td.status{color:#c62828;
font-weight:bold}tr.skip td.status{color:#777}figure{margin:1em 0}figure img{max-width:100%;height:auto;
border:1px solid #ddd}figcaption{color:#555;font-size:.9em}code{background:#f6f6f6;padding:0 .2em}
.verdict{font-weight:bold}
"""


# --- provenance helpers (also used by a run to record them in summary.json) -----------

def git_revision(path=None) -> str | None:
    """The short git revision of the checkout holding ``path`` (this package by default), with
    ``-dirty`` when tracked files differ from it; None outside a git checkout or without git.
    Asked once per process and folder (a sweep's points do not each run git)."""
    return _git_revision(str(Path(path) if path is not None else Path(__file__).resolve().parent))


@functools.lru_cache(maxsize=8)
def _git_revision(where: str) -> str | None:
    try:
        rev = subprocess.run(["git", "-C", str(where), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                             text=True, timeout=10)
        if rev.returncode != 0 or not rev.stdout.strip():
            return None
        dirty = subprocess.run(["git", "-C", str(where), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
        return rev.stdout.strip() + ("-dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None


def fmu_guid(path) -> str | None:
    """The ``guid`` of an FMU's modelDescription.xml (its build id), or None if it cannot be read."""
    import xml.etree.ElementTree as ET

    try:
        with zipfile.ZipFile(path) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        return root.get("guid")
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return None


# --- HTML pieces ---------------------------------------------------------------------

#: characters XML 1.0 and HTML forbid in a document (C0 controls but tab, newline, carriage return;
#: DEL and the C1 controls; lone surrogates; U+FFFE, U+FFFF): shown as \\xNN / \\uNNNN text instead
_FORBIDDEN = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]")


def _visible(m) -> str:
    c = ord(m.group())
    return f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}"


def _e(x) -> str:
    """``x`` as HTML text: escaped, and the characters a document may not hold written out as escapes."""
    return html.escape(_FORBIDDEN.sub(_visible, "" if x is None else str(x)))


def _num(x) -> str:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return _e(x)
    if isinstance(x, float) and not math.isfinite(x):
        return _e(x)
    return _e(f"{x:.6g}")


#: units shown under their SI name (an energy integrated from a power in W over s is in J)
_UNIT_NAMES = {"W.s": "J", "W s": "J", "Ws": "J"}


def unit_text(unit) -> str:
    """A unit as shown: ``W.s`` as ``J``, others as they are ("" for none)."""
    return _UNIT_NAMES.get(unit or "", unit or "")


def joules_text(text) -> str:
    """Text with the energy unit W.s written J (the same unit)."""
    import re

    return re.sub(r"(?<![\w.])W\.s\b", "J", "" if text is None else str(text))


def _short_path(p, base=None) -> str:
    """``p`` relative to the result folder ``base`` or else to the working directory, where it lies
    under one of them; otherwise as recorded."""
    if not p:
        return ""
    path = Path(str(p))
    if not path.is_absolute():
        return str(p)
    for root in ([Path(base)] if base is not None else []) + [Path.cwd()]:
        try:
            return str(path.resolve().relative_to(root.resolve()))
        except (ValueError, OSError):
            continue
    return str(p)


def _table(header, rows, classes=None, num_cols=()) -> str:
    out = ["<table><thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in header) + "</tr></thead><tbody>"]
    for i, r in enumerate(rows):
        cls = f' class="{_e(classes[i])}"' if classes else ""
        cells = []
        for j, c in enumerate(r):
            kind = ' class="num"' if j in num_cols else (' class="status"' if header[j] == "status" else "")
            cells.append(f"<td{kind}>{c}</td>")
        out.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


#: the largest PNG embedded in a report
MAX_PNG_BYTES = 64 << 20


def _figure(png: Path) -> str:
    from .files import read_bytes

    data = base64.b64encode(read_bytes(png, MAX_PNG_BYTES, "plot")).decode("ascii")
    return (f'<figure><img alt="{_e(png.name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_e(png.name)}</figcaption></figure>")


def _page(title: str, body: list[str]) -> str:
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(body)
            + f"\n<p><small>report written {stamp} by vga-fmu {_e(_version())}</small></p>\n</body></html>\n")


def _version() -> str:
    from . import __version__

    return __version__


def _read_json(path: Path):
    """The JSON document ``path`` holds; None when it is missing or unreadable as JSON. A device, a FIFO
    or a file over :data:`vga_fmu.files.MAX_JSON_BYTES` raises :class:`vga_fmu.files.InputFileError`."""
    from .files import MAX_JSON_BYTES, InputFileError, read_text

    try:
        return json.loads(read_text(path, MAX_JSON_BYTES, path.name))
    except InputFileError:
        raise
    except (OSError, ValueError, UnicodeDecodeError, RecursionError):
        return None


def _expect_type(where: str, value, types, what: str) -> None:
    if not isinstance(value, types):
        raise ValueError(f"{where}: must be {what}, got {type(value).__name__} {_short(value)}: a damaged "
                         f"or foreign summary.json (vga-fmu run writes it)")


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_run_summary(s: dict, path) -> None:
    """Refuse a run's ``summary.json`` whose sections have the wrong types, with one message naming
    the key (instead of a traceback from deep in the page): ``metrics`` and ``metric_definitions``
    mappings (of mappings), ``provenance`` a mapping whose ``fmus`` map names to mappings, ``files`` a
    list of names."""
    _expect_type(f"{path}: metrics", s.get("metrics"), dict, "a mapping of metric names to values")
    for k in s["metrics"]:
        _expect_type(f"{path}: metrics", k, str, "keyed by metric names")
    defs = s.get("metric_definitions", {})
    _expect_type(f"{path}: metric_definitions", defs, dict, "a mapping of metric names to definitions")
    for k, d in defs.items():
        _expect_type(f"{path}: metric_definitions.{k}", d, dict, "a mapping (unit, kind, ...)")
    prov = s.get("provenance", {})
    _expect_type(f"{path}: provenance", prov, dict, "a mapping (package_version, git_revision, fmus, ...)")
    fmus = prov.get("fmus") or {}
    _expect_type(f"{path}: provenance.fmus", fmus, dict, "a mapping of FMU names to {file, guid}")
    for k, v in fmus.items():
        _expect_type(f"{path}: provenance.fmus.{k}", v, dict, "a mapping (file, guid)")
    for k in ("package_version", "git_revision", "per_step_code", "scenario_file"):
        if prov.get(k) is not None:
            _expect_type(f"{path}: provenance.{k}", prov[k], (str, int, float), "a text")
    files = s.get("files", [])
    _expect_type(f"{path}: files", files, list, "a list of file names")
    for f in files:
        _expect_type(f"{path}: files", f, str, "a list of file names")


def expectations(summary: dict) -> list:
    """The expectation outcomes ``summary.json`` holds (key ``expectations`` or ``expect``), as
    :class:`vga_fmu.checks.CheckResult`; empty when the scenario has none."""
    from .checks import CheckResult

    raw = summary.get("expectations", summary.get("expect"))
    if isinstance(raw, dict):
        raw = [dict(v, name=v.get("name", k)) if isinstance(v, dict) else {"name": k, "status": str(v)}
               for k, v in raw.items()]
    if not isinstance(raw, list):
        return []
    out = []
    for item in raw:
        if not isinstance(item, dict):
            continue
        # a run's records (vga_fmu.cosim.expect: metric, measured value and bound as text) or
        # CheckResult-shaped ones (name, value, bound)
        d = {"name": item.get("name") or (f"expect.{item['metric']}" if "metric" in item else "?"),
             "value": item.get("value_text", item.get("value", "")),
             "bound": item.get("bound_text", item.get("bound", "")),
             "message": item.get("message", "")}
        if "status" in item:
            d["status"] = item["status"]
        elif "passed" in item:
            d["status"] = "pass" if item["passed"] else "fail"
        d = {k: str(v) for k, v in d.items()}
        if "seconds" in item:
            d["seconds"] = item["seconds"]
        try:
            out.append(CheckResult(**d))
        except (TypeError, ValueError):
            out.append(CheckResult(name=str(item.get("name", "?")), status="error",
                                   message=f"unreadable expectation record {item!r}"))
    return out


def _expectation_section(summary: dict) -> list[str]:
    from .checks import summary_line

    results = expectations(summary)
    if not results:
        return []
    rows = [(_e(r.status.upper()), _e(r.name), _e(joules_text(r.value)), _e(joules_text(r.bound)), _e(joules_text(r.message)))
            for r in results]
    return ["<h2>Expectations</h2>", f'<p class="verdict">{_e(summary_line(results))}</p>',
            _table(("status", "expectation", "value", "bound", "message"), rows,
                   classes=[r.status for r in results])]


def _provenance_rows(prov: dict, extra=(), base=None) -> list[tuple]:
    rows = [("package version", _e(prov.get("package_version") or _version())),
            ("git revision", _e(prov.get("git_revision") or "unknown (not a git checkout)")),
            ("per-step code", _e(prov.get("per_step_code") or "not recorded"))]
    rows += list(extra)
    fmus = prov.get("fmus") or {}
    if fmus:
        rows.append(("FMUs (build id = GUID)", "<br>".join(
            f"{_e(n)}: <code>{_e(_short_path(v.get('file'), base))}</code> {_e(v.get('guid') or 'guid unknown')}"
            for n, v in fmus.items())))
    return rows


def inside(folder: Path, name) -> Path | None:
    """``folder / name`` if it is a file inside ``folder``: a relative name without ``..`` whose real
    path (symbolic links followed) lies in the real ``folder``; None otherwise. A report embeds only
    these, so that a page shared with others carries no file from outside its result folder."""
    if not isinstance(name, str) or not name or "\x00" in name:
        return None
    rel = Path(name)
    if rel.is_absolute() or ".." in rel.parts or name.startswith(("/", "\\")):
        return None
    p = folder / rel
    try:
        real, root = p.resolve(strict=True), folder.resolve(strict=True)
    except (OSError, RuntimeError):
        return None
    if root not in real.parents or not p.is_file():
        return None
    return p


def _plots(folder: Path, names) -> list[str]:
    names = list(dict.fromkeys(str(n) for n in names if str(n).endswith(".png")))
    pngs, left = [], []
    for n in names:
        p = inside(folder, n)
        if p is not None:
            pngs.append(p)
        elif os.path.lexists(folder / n):  # there, but outside the folder (or a link out of it)
            left.append(n)
    if not pngs and not left:
        return []
    out = ["<h2>Plots</h2>"] + [_figure(p) for p in pngs]
    if left:
        out.append("<p>Not embedded (outside this result folder): "
                   + ", ".join(f"<code>{_e(n)}</code>" for n in left) + "</p>")
    return out


# --- the three reports ---------------------------------------------------------------

def write_run_report(folder) -> Path:
    """Write ``report.html`` of a run's result folder (``summary.json``, plots) and return it."""
    from .files import write_text_atomic

    folder = Path(folder)
    s = _read_json(folder / "summary.json")
    if not isinstance(s, dict) or "metrics" not in s:
        raise ValueError(f"{folder}: no summary.json of a run (with 'metrics') to report on")
    check_run_summary(s, folder / "summary.json")
    defs = s.get("metric_definitions", {})
    rows = []
    for name, value in s["metrics"].items():
        d = defs.get(name, {})
        unit = _e(unit_text(d.get("unit")))
        if isinstance(value, dict):  # a table of its own: one row per term, the definition on the first
            for i, (k, v) in enumerate(value.items()):
                rows.append((f"{_e(name)}: <code>{_e(k)}</code>", _num(v), unit,
                             _e(_describe_metric(d)) if i == 0 else ""))
            continue
        rows.append((_e(name), _num(value), unit, _e(_describe_metric(d))))
    prov = s.get("provenance", {})
    settings = [("scenario file", f"<code>{_e(_short_path(prov.get('scenario_file') or s.get('source'), folder))}</code>"),
                ("overrides", _e(json.dumps(prov.get("overrides", s.get("overrides")) or {}))),
                ("backend / algorithm", _e(f"{s.get('backend')} / {s.get('algorithm')}")),
                ("step / stop time", _e(f"{s.get('step'):g} s / {s.get('stop_time'):g} s")
                 if isinstance(s.get("step"), (int, float)) and isinstance(s.get("stop_time"), (int, float))
                 else ""),
                ("wall time: build / run / total", _e(" / ".join(
                    f"{s[k]:.2f} s" if isinstance(s.get(k), (int, float)) else "-"
                    for k in ("wall_time_build_s", "wall_time_run_s", "wall_time_total_s")))),
                ("real-time factor (simulated s per wall s)", _num(s.get("real_time_factor"))),
                ("Python", _e(s.get("python")))]
    body = [f"<h1>{_e(s.get('scenario'))}</h1>", f"<p>{_e(s.get('description') or '')}</p>",
            "<h2>Summary</h2>", _table(("metric", "value", "unit", "definition"), rows, num_cols=(1,))]
    body += _expectation_section(s)
    body += _plots(folder, s.get("files", sorted(p.name for p in folder.glob("*.png"))))
    body += ["<h2>Provenance</h2>", _table(("item", "value"), _provenance_rows(prov, settings, folder))]
    files = [n for n in s.get("files", []) if n != REPORT]
    if files:
        body.append("<p>Files of this result: " + ", ".join(f"<code>{_e(n)}</code>" for n in files) + "</p>")
    return write_text_atomic(folder / REPORT, _page(f"vga-fmu run: {s.get('scenario')}", body))


def _describe_metric(d: dict) -> str:
    if not d:
        return ""
    kind = d.get("kind") or d.get("type") or ""
    what = d.get("of") or d.get("y") or d.get("variable") or ""
    rest = {k: v for k, v in d.items() if k not in ("unit", "kind", "type", "of", "y", "variable")}
    text = " ".join(str(x) for x in (kind, what if isinstance(what, str) else ", ".join(map(str, what))) if x)
    if rest:
        text += (" " if text else "") + ", ".join(
            f"{k} {v:g} s" if k in ("from", "to") and isinstance(v, (int, float))
            else f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}"
            for k, v in rest.items())
    return text


def write_sweep_report(folder, sweep=None, fmu_dir=None) -> Path:
    """Write ``report.html`` of a sweep's result folder (``sweep.csv``, ``sweep.png``, its marker).

    ``sweep``: the :class:`vga_fmu.sweep.Sweep` (or its file) the folder was made from, for its
    source, point function and scenario; without it the marker's sweep name is shown.
    ``fmu_dir``: the folder of the FMUs the points ran (default ``./fmus``), for their build ids.
    """
    from .files import read_csv, write_text_atomic

    folder = Path(folder)
    if not (folder / "sweep.csv").is_file():
        raise ValueError(f"{folder}: no sweep.csv to report on")
    marker = _read_json(folder / ".vga-fmu-sweep.json")
    marker = marker if isinstance(marker, dict) else {}
    rows = read_csv(folder / "sweep.csv")
    columns = list(rows[0]) if rows else []
    name = getattr(sweep, "name", None) or marker.get("sweep") or folder.name
    failed = [r for r in rows if r.get("error")]
    body = [f"<h1>sweep {_e(name)}</h1>",
            f"<p>{_e(getattr(sweep, 'description', '') or '')}</p>",
            "<h2>Summary</h2>",
            f"<p>{len(rows)} points, {len(rows) - len(failed)} finished, {len(failed)} failed.</p>",
            "<h2>Table (sweep.csv)</h2>",
            _table(columns, [tuple(_cell(r.get(c)) for c in columns) for r in rows],
                   num_cols=tuple(range(len(columns))))]
    body += _plots(folder, ["sweep.png"])
    extra = [("sweep", _e(name))]
    for attr, label in (("source", "sweep file"), ("point", "point function"), ("scenario", "scenario")):
        v = getattr(sweep, attr, None)
        if v:
            extra.append((label, f"<code>{_e(v)}</code>"))
    body += ["<h2>Provenance</h2>", _table(("item", "value"), _provenance_rows(_fmu_provenance(fmu_dir), extra))]
    return write_text_atomic(folder / REPORT, _page(f"vga-fmu sweep: {name}", body))


def _cell(v) -> str:
    try:
        return _num(float(v)) if v not in (None, "") else ""
    except ValueError:
        return _e(v)


def _fmu_provenance(fmu_dir=None) -> dict:
    """Git revision, per-step code and build ids of the actuator FMUs in ``fmu_dir`` (./fmus)."""
    from . import compiled

    fmu_dir = Path(fmu_dir) if fmu_dir is not None else Path.cwd() / "fmus"
    names = ("VgaKinematics", "VgaDrive", "VgaCurrentController", "VgaAngleController", "VgaForceController")
    fmus = {n: {"file": str(fmu_dir / f"{n}.fmu"), "guid": fmu_guid(fmu_dir / f"{n}.fmu")}
            for n in names if (fmu_dir / f"{n}.fmu").is_file()}
    code = _process_code_path() + " (Figs. 4, 5, 7)"
    if fmus:
        code += f"; FMUs: {compiled.fmu_status(next(iter(fmus.values()))['file'])}"
    return {"git_revision": git_revision(), "per_step_code": code, "fmus": fmus}


def _process_code_path() -> str:
    from . import compiled

    st = compiled.status()
    return f"{'compiled' if st['path'] == 'compiled' else 'pure Python'} in this process ({st['reason']})"


def write_paper_report(folder, fmu_dir=None) -> Path:
    """Write ``report.html`` of ``vga-fmu paper``'s folder (``summary.json``: numbers per figure).

    ``fmu_dir``: the folder of the FMUs the figures ran (default ``./fmus``), for their build ids
    and per-step code."""
    from .files import write_text_atomic

    folder = Path(folder)
    s = _read_json(folder / "summary.json")
    if not isinstance(s, dict) or not any(k.startswith("fig") for k in s):
        raise ValueError(f"{folder}: no summary.json of vga-fmu paper (figN keys) to report on")
    body = ["<h1>vga-fmu paper: the figures of Evers et al., IEEE IV 2008</h1>",
            "<p>Figures 4, 5, 7 from the library, Fig. 6 through the VgaDrive FMU, Figs. 11 and 12 "
            "through the co-simulation master; docs/paper-comparison.md lays each beside the paper.</p>",
            "<h2>Summary</h2>"]
    for fig in sorted((k for k in s if k.startswith("fig")), key=lambda k: int("".join(c for c in k if c.isdigit()) or 0)):
        nums = s[fig]
        if not isinstance(nums, dict):
            continue
        rows = [(_e(k), _num(v), _e(_unit_of(k))) for k, v in nums.items()]
        body += [f"<h3>{_e(fig.replace('fig', 'Fig. '))}</h3>", _table(("number", "value", "unit"), rows, num_cols=(1,))]
    body += _plots(folder, sorted(p.name for p in folder.glob("*.png")))
    body += ["<h2>Provenance</h2>", _table(("item", "value"), _provenance_rows(_fmu_provenance(fmu_dir)))]
    return write_text_atomic(folder / REPORT, _page("vga-fmu paper", body))


#: unit suffixes of the key names of vga-fmu paper's summary.json
_SUFFIX_UNITS = (("_N_per_mm", "N/mm"), ("_Nm", "N m"), ("_rpm", "rpm"), ("_deg", "deg"), ("_Hz", "Hz"),
                 ("_W", "W"), ("_N", "N"), ("_s", "s"), ("_J", "J"), ("_A", "A"), ("_V", "V"))


def _unit_of(key: str) -> str:
    for suffix, unit in _SUFFIX_UNITS:
        if key.endswith(suffix) or f"{suffix}_" in key:
            return unit
    return "1" if "share" in key or "relative" in key or "ratio" in key else ""


def write_report(folder) -> Path:
    """Write the report a folder calls for: a run's, a sweep's or ``vga-fmu paper``'s."""
    folder = Path(folder)
    if (folder / "sweep.csv").is_file():
        return write_sweep_report(folder)
    s = _read_json(folder / "summary.json")
    if isinstance(s, dict) and "metrics" in s:
        return write_run_report(folder)
    if isinstance(s, dict) and any(k.startswith("fig") for k in s):
        return write_paper_report(folder)
    raise ValueError(f"{folder}: not a result folder of vga-fmu run, sweep or paper "
                     f"(no summary.json with metrics, no sweep.csv)")
