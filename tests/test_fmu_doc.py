"""Each built FMU carries documentation/index.html: what it is, every variable of its model
description with unit and range, the validated communication step and how to cite the paper."""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from html.parser import HTMLParser

import pytest

from vga_fmu.fmi.models import FMU_MODULES


class Rows(HTMLParser):
    def __init__(self, text):
        super().__init__()
        self.rows, self.h1, self._row, self._cell, self._in_h1 = [], "", None, None, False
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        if tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = ""
        elif tag == "h1":
            self._in_h1 = True

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr":
            self.rows.append(self._row)
        elif tag == "h1":
            self._in_h1 = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data
        if self._in_h1:
            self.h1 += data


@pytest.mark.parametrize("name", list(FMU_MODULES))
def test_documentation_in_the_built_fmu(fmu_paths, name):
    with zipfile.ZipFile(fmu_paths[name]) as z:
        md = ET.fromstring(z.read("modelDescription.xml"))
        text = z.read("documentation/index.html").decode("utf-8")
    page = Rows(text)
    assert page.h1 == name
    header, rows = page.rows[0], {r[0]: dict(zip(page.rows[0], r)) for r in page.rows[1:]}
    assert header == ["name", "kind", "unit", "start", "range", "description"]
    for sv in md.iter("ScalarVariable"):
        row = rows[sv.get("name")]
        typ = next(iter(sv))
        assert row["unit"] == typ.get("unit", "") and row["description"] == sv.get("description")
        lo, hi = typ.get("min"), typ.get("max")
        if lo is None and hi is None:
            assert row["range"] == ""
        else:  # to 6 significant digits: 0.785398 for pi/4
            a, b = row["range"].split(" to ")
            for shown, declared in ((a, lo), (b, hi)):
                if declared is not None:
                    assert float(shown) == pytest.approx(float(declared), rel=1e-5) and len(shown) <= 12
        if typ.get("start") is not None and typ.tag == "Real":
            assert float(row["start"]) == pytest.approx(float(typ.get("start")), rel=1e-5, abs=1e-300)
        assert row["kind"].startswith(sv.get("causality", "local"))
    assert len(rows) == len(list(md.iter("ScalarVariable")))
    assert md.get("guid") in text
    assert "doi:10.1109/IVS.2008.4621197" in text and "@inproceedings" in text
    assert "<pre>" + name not in text  # no one-line <pre> repeating the introduction
    if name == "VgaActuator":
        assert "Validated for communication steps up to 0.001 s" in text
        assert "What it is" in text and "control steps of at most <code>dt_control</code>" in text
    else:
        assert "Default experiment step" in text
