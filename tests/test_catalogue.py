"""docs/fmus.md is the catalogue the code gives (python -m vga_fmu.fmi.catalogue --write regenerates it)."""

import re
from pathlib import Path

from vga_fmu import contract
from vga_fmu.fmi import catalogue
from vga_fmu.fmi.models import FMU_MODULES

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "fmus.md"


def test_docs_fmus_md_is_up_to_date():
    assert DOC.read_text(encoding="utf-8") == catalogue.render(), \
        "docs/fmus.md is stale: run python -m vga_fmu.fmi.catalogue --write"


def test_check_and_write(tmp_path, capsys):
    path = tmp_path / "fmus.md"
    assert catalogue.main(["--check", "--path", str(path)]) == 1  # missing
    assert catalogue.main(["--write", "--path", str(path)]) == 0
    assert catalogue.main(["--check", "--path", str(path)]) == 0
    path.write_text(path.read_text().replace("| `U` | `V` |", "| `U` | `mV` |"))
    assert catalogue.main(["--check", "--path", str(path)]) == 1
    assert "stale" in capsys.readouterr().err
    assert [p.name for p in tmp_path.iterdir()] == ["fmus.md"]  # no temporary file left


def test_every_fmu_and_every_published_variable_with_its_start_and_range():
    text = DOC.read_text(encoding="utf-8")
    heads = re.findall(r"^## (\w+)$", text, re.M)
    assert heads == list(FMU_MODULES)
    for name in FMU_MODULES:
        section = text.split(f"\n## {name}\n", 1)[1].split("\n## ", 1)[0]
        published = contract.load(name)
        assert f"Contract version {published['version']};" in section
        assert ", ".join(f"`{c}`" for c in published["behaviour"]) + "." in section
        for v in published["variables"]:
            (row,) = [ln for ln in section.splitlines() if ln.startswith(f"| `{v['name']}` |")]
            cells = [c.strip() for c in row.strip("|").split(" | ")]
            if v["causality"] == "output":
                continue
            start = float(cells[2]) if v["type"] == "Real" else cells[2] == "true"
            assert start == v["start"], (name, v["name"], cells)
            if v["min"] is not None:
                lo, hi = (float(x) for x in cells[3].strip("[]").split(","))
                assert (lo, hi) == (v["min"], v["max"]), (name, v["name"])
