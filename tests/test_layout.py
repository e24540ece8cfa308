"""The FMU's documentation/index.html and a run's report.html in headless Chromium at 1280 px (and the
FMU page at 800 and 1920 px): nothing overflows the window horizontally, and every table column is at
least a few characters wide (no one-character description column)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from vga_fmu.cosim import run_scenario

ROOT = Path(__file__).resolve().parent.parent
MIN_COLUMN_CH = 4  # the narrowest column, in widths of the digit 0 of the page's font

_MEASURE = """<script>
window.addEventListener('load', () => {
  const s = document.createElement('span'); s.textContent = '0000000000';
  document.body.appendChild(s); const ch = s.getBoundingClientRect().width / 10; s.remove();
  const tables = [...document.querySelectorAll('table')].map(t => {
    const row = t.rows[0];
    return [...row.cells].map(c => [c.textContent.trim(), c.getBoundingClientRect().width / ch]);
  });
  const wide = [...document.querySelectorAll('body *')].filter(e => e.getBoundingClientRect().right > innerWidth + 0.5)
    .map(e => e.tagName + ' ' + (e.textContent || '').trim().slice(0, 40));
  const out = document.createElement('pre'); out.id = 'layout';
  out.textContent = JSON.stringify({scrollWidth: document.documentElement.scrollWidth, innerWidth: innerWidth,
                                    tables: tables, wide: wide.slice(0, 5)});
  document.body.appendChild(out);
});
</script>"""


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


needs_chromium = pytest.mark.skipif(_chromium() is None, reason="no Chromium installed (apt-get install -y "
                                                                 "chromium; .ci/run installs it)")


def layout(page: Path, tmp_path: Path, width: int = 1280) -> dict:
    """The page's measurements in Chromium at ``width`` px: scrollWidth, innerWidth, each table's
    columns as (header, width in ch)."""
    probe = tmp_path / f"probe_{width}_{page.name}"
    probe.write_text(page.read_text().replace("</body>", _MEASURE + "</body>"))
    cmd = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--hide-scrollbars", f"--window-size={width},1000", "--virtual-time-budget=5000", "--dump-dom",
           probe.as_uri()]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path).stdout
    m = re.search(r'<pre id="layout">(.*?)</pre>', dom, re.S)
    assert m, f"no measurement from Chromium: {dom[-500:]}"
    import html

    return json.loads(html.unescape(m.group(1)))


def check(m: dict, what: str) -> None:
    assert m["innerWidth"] > 0
    assert m["scrollWidth"] <= m["innerWidth"], f"{what}: overflows ({m['scrollWidth']} > {m['innerWidth']} px): {m['wide']}"
    for cols in m["tables"]:
        narrow = [(h, round(w, 1)) for h, w in cols if w < MIN_COLUMN_CH]
        assert not narrow, f"{what}: columns under {MIN_COLUMN_CH} characters: {narrow}"


@needs_chromium
@pytest.mark.fmu
@pytest.mark.parametrize("name", ["VgaActuator", "FullCar"])
def test_fmu_page_fits_800_to_1920_px(fmu_paths, tmp_path, name):
    page = tmp_path / f"{name}.html"
    with zipfile.ZipFile(fmu_paths[name]) as z:
        page.write_bytes(z.read("documentation/index.html"))
    for width in (1280, 800, 1920):
        m = layout(page, tmp_path, width)
        check(m, f"{name} documentation at {width} px")
        assert len(m["tables"]) == 1 and len(m["tables"][0]) >= 5


@needs_chromium
@pytest.mark.unit
def test_the_probe_sees_an_overflow_and_a_narrow_column(tmp_path):
    """The check can fail: a page wider than the window, and a table squeezed to one character."""
    wide = tmp_path / "wide.html"
    wide.write_text("<html><body><pre>" + "x" * 400 + "</pre></body></html>")
    with pytest.raises(AssertionError, match="overflows"):
        check(layout(wide, tmp_path), "wide")
    narrow = tmp_path / "narrow.html"
    narrow.write_text("<html><body><table><tr><td>" + "word " * 300 + "</td><td style='width:1px'>a b c</td>"
                      "</tr></table></body></html>")
    with pytest.raises(AssertionError, match="columns under"):
        check(layout(narrow, tmp_path), "narrow")


@needs_chromium
@pytest.mark.unit
def test_a_run_report_fits_1280_px(tmp_path):
    out = tmp_path / "run"
    run_scenario(ROOT / "scenarios" / "fig11_force_tracking.yaml", backend="direct", out_dir=out, plots=True)
    check(layout(out / "report.html", tmp_path), "fig11 report.html")


@needs_chromium
@pytest.mark.e2e
def test_a_full_car_report_with_an_energy_split_fits_1280_px(tmp_path):
    """The cornering run's report: its energy split as rows of the summary table, energies in J, the
    FMU and scenario paths short."""
    out = tmp_path / "run"
    res = run_scenario(ROOT / "scenarios" / "full_car_cornering.yaml", backend="direct", out_dir=out, plots=True)
    assert isinstance(res.metrics["vga_energy_split"], dict)
    check(layout(out / "report.html", tmp_path), "cornering report.html")
    text = (out / "report.html").read_text()
    assert "{&#x27;" not in text and "{'" not in text  # no raw dict
    for term in res.metrics["vga_energy_split"]:
        assert f"vga_energy_split: <code>{term}</code>" in text
    assert "W.s" not in text
