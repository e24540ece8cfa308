"""The test tiers: every test module has one (tests/conftest.py, TIERS), declared in pyproject.toml."""

import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    tomllib = None

from conftest import TIERS

HERE = Path(__file__).resolve().parent
MARKERS = ("unit", "fmu", "e2e", "campaign")


def own_tier(path: Path) -> str | None:
    """The tier a test module gives itself, at module level: ``pytestmark = pytest.mark.TIER``."""
    import ast

    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] == ["pytestmark"]:
            v = node.value
            if isinstance(v, ast.Attribute) and v.attr in MARKERS and ast.unparse(v.value) == "pytest.mark":
                return v.attr
    return None


def test_every_test_module_has_a_tier_and_no_tier_names_a_missing_module():
    """A module's tier is its row in TIERS or, for a module without one (a new FMU's test), its own
    ``pytestmark = pytest.mark.TIER``."""
    modules = {p.stem for p in HERE.glob("test_*.py")}
    untiered = sorted(m for m in modules - set(TIERS) if own_tier(HERE / f"{m}.py") is None)
    assert untiered == [], "add these modules to TIERS in tests/conftest.py (or give each pytestmark)"
    assert sorted(set(TIERS) - modules) == [], "TIERS names modules that do not exist"
    assert set(TIERS.values()) <= set(MARKERS)


def test_the_tiers_are_declared_and_the_default_run_deselects_e2e_and_campaign():
    text = (HERE.parent / "pyproject.toml").read_text()
    if tomllib is None:
        for m in MARKERS:
            assert f'"{m}: ' in text
        return
    opts = tomllib.loads(text)["tool"]["pytest"]["ini_options"]
    assert sorted(m.split(":")[0] for m in opts["markers"]) == sorted(MARKERS)
    assert "--strict-markers" in opts["addopts"] and "-m 'not e2e and not campaign'" in opts["addopts"]
