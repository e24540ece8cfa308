"""report.html of a run, a sweep and ``vga-fmu paper``: self-contained (no file or network reads),
the summary with units, the expectations where summary.json has them, the plots, the provenance;
``vga-fmu report DIR`` regenerates it. Checked by parsing the HTML (html.parser) and, where Chromium
is installed (.ci/run installs it), in a real headless browser."""

from __future__ import annotations

import base64
import json
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from vga_fmu import __version__, report
from vga_fmu.cli import main as cli_main
from vga_fmu.cosim import run_scenario

ROOT = Path(__file__).resolve().parent.parent
PNG = b"\x89PNG\r\n\x1a\n"


class Page(HTMLParser):
    """What a reader sees: headings, table rows (cells as text), images, every resource reference."""

    def __init__(self, text: str):
        super().__init__()
        self.headings, self.tables, self.images, self.refs, self.row_classes = [], [], [], [], []
        self._cell = self._row = None
        self._heading = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("src", "href"):
            if key in a:
                self.refs.append(a[key])
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
            self.row_classes.append(a.get("class"))
        elif tag in ("td", "th"):
            self._cell = ""
        elif tag in ("h1", "h2", "h3"):
            self._heading = ""
        elif tag == "img":
            self.images.append(a)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._row is not None:
            self._row.append(self._cell.strip())
            self._cell = None
        elif tag == "tr":
            self.tables[-1].append(self._row)
            self._row = None
        elif tag in ("h1", "h2", "h3"):
            self.headings.append(self._heading.strip())
            self._heading = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        if self._heading is not None:
            self._heading += data

    def table_after(self, heading: str) -> dict:
        """The two-column or metric table under a heading, as first cell -> row."""
        i = [h for h in self.headings if h.startswith(("Summary", "Provenance", "Expectations", "Table"))]
        idx = i.index(heading)
        rows = self.tables[idx]
        return {r[0] if heading != "Expectations" else r[1]: r for r in rows[1:]}


def self_contained(page: Page) -> None:
    assert page.refs, "no images"
    assert all(r.startswith("data:image/png;base64,") for r in page.refs), page.refs
    for img in page.images:
        assert base64.b64decode(img["src"].split(",", 1)[1])[:8] == PNG


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "fig11"
    res = run_scenario(ROOT / "scenarios" / "fig11_force_tracking.yaml", backend="direct", out_dir=out,
                       overrides={"drive.friction": False}, progress=PROGRESS, log=LOG.append)
    return out, res


class _Progress:
    """Records the order of the run's progress calls."""

    def __init__(self):
        self.calls = []

    def start(self):
        self.calls.append("start")

    def __call__(self, k, n):
        self.calls.append((k, n))


PROGRESS, LOG = _Progress(), []


def test_run_progress_starts_with_the_master_and_says_the_code_path(run_dir):
    """The progress clock starts when the master starts (the build and loading are their own stage),
    and the run says which per-step code it runs, as its summary records."""
    _, res = run_dir
    assert PROGRESS.calls[0] == "start" and PROGRESS.calls.count("start") == 1
    assert PROGRESS.calls[-1][0] == PROGRESS.calls[-1][1]  # the last call: done
    code = res.summary["provenance"]["per_step_code"]
    assert f"per-step code: {code}" in LOG
    assert res.summary["wall_time_build_s"] >= 0.0 and res.summary["wall_time_run_s"] > 0.0


def test_run_report(run_dir):
    out, res = run_dir
    assert out / "report.html" in res.files and (out / "report.html").is_file()
    page = Page((out / "report.html").read_text())
    self_contained(page)
    assert page.headings[:4] == ["fig11_force_tracking", "Summary", "Expectations", "Plots"]
    exp = page.table_after("Expectations")  # the scenario's expect: section, each with its outcome
    assert {r.name for r in res.expectations} == set(exp)
    assert all(exp[r.name][0] == r.status.upper() for r in res.expectations)
    summary = page.table_after("Summary")
    for name, value in res.metrics.items():
        unit = res.summary["metric_definitions"][name]["unit"] or ""
        assert summary[name][1] == f"{value:.6g}" and summary[name][2] == ("J" if unit == "W.s" else unit)
    # the plots are the PNGs of the folder, byte for byte
    assert [base64.b64decode(i["src"].split(",", 1)[1]) for i in page.images] == [(out / "fig11.png").read_bytes()]
    prov = page.table_after("Provenance")
    assert prov["package version"][1] == __version__
    assert prov["per-step code"][1].startswith(("compiled in this process", "pure Python in this process"))
    assert prov["scenario file"][1].endswith("fig11_force_tracking.yaml")
    assert json.loads(prov["overrides"][1]) == {"drive.friction": False}
    assert res.summary["provenance"]["git_revision"] == report.git_revision()


def test_report_command_regenerates_and_shows_expectations(run_dir, tmp_path, capsys):
    src, _ = run_dir
    out = tmp_path / "copy"
    shutil.copytree(src, out)
    (out / "report.html").unlink()
    s = json.loads((out / "summary.json").read_text())
    s["expectations"] = [{"name": "expect.rms_force_error", "status": "pass", "value": "8.1 N", "bound": "<= 10 N"},
                         {"name": "expect.peak_power", "status": "fail", "value": "2900 W", "bound": "<= 2000 W",
                          "message": "peak power above the bound"}]
    (out / "summary.json").write_text(json.dumps(s))
    assert cli_main(["report", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out / "report.html")
    page = Page((out / "report.html").read_text())
    exp = page.table_after("Expectations")
    assert exp["expect.rms_force_error"][0] == "PASS" and exp["expect.peak_power"][0] == "FAIL"
    assert "pass" in page.row_classes and "fail" in page.row_classes
    assert cli_main(["report", str(tmp_path)]) == 2  # not a result folder: refused, nothing written
    assert not (tmp_path / "report.html").exists()


def test_sweep_report(tmp_path):
    """The sweep's report from a folder as the sweep writes it (sweep.csv, sweep.png, its marker)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vga_fmu import plotstyle as S

    d = tmp_path / "sw"
    d.mkdir()
    rows = ["f_Hz,friction,P_mean_W,error", "1.0,true,12.5,", "5.0,true,80.25,", "10.0,true,,point failed"]
    (d / "sweep.csv").write_text("\n".join(rows) + "\n")
    (d / ".vga-fmu-sweep.json").write_text(json.dumps({"written_by": "vga-fmu sweep", "sweep": "mini",
                                                        "files": ["sweep.csv", "sweep.png", "cache/"]}))
    fig, ax = plt.subplots()
    ax.plot([1, 5], [12.5, 80.25], label="P_mean")
    ax.set(xlabel="frequency [Hz]", ylabel="mean power [W]")
    S.save(fig, d / "sweep.png")
    path = report.write_report(d)
    page = Page(path.read_text())
    self_contained(page)
    assert page.headings[0] == "sweep mini"
    assert "Table (sweep.csv)" in page.headings
    table = page.tables[0]
    assert table[0] == ["f_Hz", "friction", "P_mean_W", "error"] and table[2][2] == "80.25"
    assert table[3][3] == "point failed"
    assert "3 points, 2 finished, 1 failed." in path.read_text()


def test_paper_report(tmp_path):
    from vga_fmu.analysis import paper

    res = paper.write_paper(tmp_path / "paper", figures=("4", "5", "7"), progress=False)
    path = tmp_path / "paper" / "report.html"
    assert path in res["files"]
    page = Page(path.read_text())
    self_contained(page)
    assert {"Fig. 4", "Fig. 5", "Fig. 7"} <= set(page.headings)
    assert len(page.images) == 3
    text = path.read_text()
    assert "F_act_alpha0_gamma0_N" in text and "<td>N</td>" in text


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


@pytest.mark.skipif(_chromium() is None, reason="no Chromium installed (apt-get install -y chromium; .ci/run "
                                                "installs it): the report is checked by html.parser only")
def test_report_in_a_headless_browser(run_dir, tmp_path):
    """Chromium, offline, renders the page: the DOM it builds has the tables and every image decoded."""
    out, res = run_dir
    cmd = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--virtual-time-budget=5000",
           "--run-all-compositor-stages-before-draw", "--dump-dom", (out / "report.html").as_uri()]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path).stdout
    page = Page(dom)
    assert page.headings[:4] == ["fig11_force_tracking", "Summary", "Expectations", "Plots"]
    assert set(res.metrics) <= set(page.table_after("Summary"))
    shot = tmp_path / "shot.png"
    subprocess.run(cmd[:-2] + ["--window-size=1200,1600", f"--screenshot={shot}", (out / "report.html").as_uri()],
                   capture_output=True, timeout=120, cwd=tmp_path)
    from PIL import Image

    with Image.open(shot) as im:  # the page rendered: not a blank screen
        colours = np.asarray(im.convert("L")).std()
    assert colours > 10
