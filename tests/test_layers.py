"""The package's structure, read from its source: one direction of imports, no circle, no private
name used across modules (vga_fmu._layers holds the layer table; CONTRIBUTING.md, "Layers").

Imports at module level and inside functions count alike, relative ones resolved: a function-level
import of a module above is still a dependency on it.
"""

import textwrap

import pytest

from vga_fmu import _layers as L

pytestmark = pytest.mark.unit

#: uses of another module's private name that stay, each with its reason (empty: none stays)
PRIVATE_ALLOWED: dict[tuple[str, str], str] = {}


@pytest.fixture(scope="module")
def graph():
    return L.import_graph()


def test_every_module_is_in_exactly_one_layer(graph):
    edges, _ = graph
    layer = L.layer_of(names=edges)  # raises for a module listed twice
    assert sorted(set(edges) - set(layer)) == [], "modules in no layer of vga_fmu._layers.LAYERS"
    assert sorted(set(layer) - set(edges)) == [], "layer entries that name no module"


def test_every_import_names_a_module_that_exists(graph):
    edges, _ = graph
    found = L.unknown_imports(edges)
    assert found == [], "imports of vga_fmu modules that do not exist:\n" + "\n".join(found)


def test_no_import_circle(graph):
    edges, _ = graph
    found = [" -> ".join(chain) for chain in L.cycles(edges)]
    assert found == [], "import circles:\n" + "\n".join(found)


def test_no_import_up_the_layers(graph):
    edges, _ = graph
    found = L.up_imports(edges)
    assert found == [], "imports of a higher layer:\n" + "\n".join(found)


def test_no_private_name_of_another_module(graph):
    _, private = graph
    found = sorted(f"{mod}, line {line}: {name}" for mod, line, name in private
                   if (mod, name) not in PRIVATE_ALLOWED)
    assert found == [], "private names used by another module:\n" + "\n".join(found)
    used = {(mod, name) for mod, _, name in private}
    assert sorted(set(PRIVATE_ALLOWED) - used) == [], "allowed private uses that are gone: drop them"


# --- the reader itself, on a package made for it -----------------------------------------------

def _package(root, files: dict):
    for rel, text in files.items():
        path = root / "vga_fmu" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return root / "vga_fmu"


def test_the_reader_finds_circles_up_imports_and_private_names(tmp_path):
    src = _package(tmp_path, {
        "__init__.py": "",
        "low.py": """\
            def f():
                from .pkg import high  # inside a function, relative: still an import
                return high
            """,
        "pkg/__init__.py": "from ..low import f\n",
        "pkg/high.py": """\
            import vga_fmu.low as lo
            from vga_fmu.pkg import _hidden_module
            from . import _own
            from ..low import _secret, __doc__

            def g():
                return lo._other + lo.__name__
            """,
        "pkg/_hidden_module.py": "",
        "pkg/_own.py": "",
        "alone.py": "import os\n\n\ndef gone():\n    from .moved import x\n    from ..above import y\n    return x, y\n",
    })
    edges, private = L.import_graph(src)
    assert set(edges) == {"vga_fmu", "vga_fmu.low", "vga_fmu.pkg", "vga_fmu.pkg.high", "vga_fmu.pkg._hidden_module",
                          "vga_fmu.pkg._own", "vga_fmu.alone"}
    assert edges["vga_fmu.low"] == {"vga_fmu.pkg.high": [2]}
    assert set(edges["vga_fmu.pkg.high"]) == {"vga_fmu.low", "vga_fmu.pkg._hidden_module", "vga_fmu.pkg._own"}
    assert L.cycles(edges) == [["vga_fmu.low", "vga_fmu.pkg.high", "vga_fmu.low"]]
    assert L.unknown_imports(edges) == ["vga_fmu.alone -> vga_fmu.<..above beyond the package>, line 6",
                                        "vga_fmu.alone -> vga_fmu.moved, line 5"]
    layers = (("bottom", "", ("vga_fmu", "vga_fmu.low", "vga_fmu.alone")),
              ("top", "", ("vga_fmu.pkg", "vga_fmu.pkg.high", "vga_fmu.pkg._hidden_module", "vga_fmu.pkg._own")))
    assert L.up_imports(edges, layers) == ["vga_fmu.low (bottom) -> vga_fmu.pkg.high (top), line 2"]
    assert sorted(name for _, _, name in private) == [
        "vga_fmu.low._other", "vga_fmu.low._secret", "vga_fmu.pkg._hidden_module", "vga_fmu.pkg._own"]


def test_no_command_line_below_the_cli_layer():
    found = L.command_line_outside()
    assert found == [], "argparse or add_parser outside the cli layer (move it into vga_fmu.cli):\n" + \
        "\n".join(found)


def test_the_reader_finds_command_line_code_below_the_top_layer(tmp_path):
    src = _package(tmp_path, {
        "__init__.py": "",
        "lib.py": """\
            def main(argv=None):
                import argparse as ap  # inside a function: still found
                return ap

            def add_parser(sub):
                return sub
            """,
        "other.py": "from argparse import ArgumentParser\n",
        "plain.py": "import sys\n\n\ndef parse(argv):\n    return argv\n",
        "cli/__init__.py": "import argparse\n\n\ndef add_parser(sub):\n    return sub\n",
    })
    layers = (("low", "", ("vga_fmu", "vga_fmu.lib", "vga_fmu.other", "vga_fmu.plain")),
              ("cli", "", ("vga_fmu.cli",)))
    assert L.command_line_outside(src, layers) == ["vga_fmu.lib, line 2: import argparse",
                                                   "vga_fmu.lib, line 5: def add_parser",
                                                   "vga_fmu.other, line 1: from argparse import"]
    assert L.command_line_outside(src, layers[:1] + (("cli", "", ("vga_fmu.cli", "vga_fmu.lib", "vga_fmu.other")),)) \
        == []


def test_a_main_guard_is_an_entry_point_not_a_dependency(tmp_path):
    """What a module's ``if __name__ == "__main__":`` block imports (its command line, above it) is
    neither an import up nor a circle; the same import outside the block is both; a guard's import of
    a module that does not exist is still found."""
    guard = """\
        def run():
            return 0


        if __name__ == "__main__":
            from vga_fmu.cli import main{}

            main()
        """
    files = {"__init__.py": "", "cli.py": "from .lib import run\n\n\ndef main():\n    return run()\n",
             "lib.py": guard.format(""), "gone.py": guard.format("\n            from .moved import x")}
    layers = (("low", "", ("vga_fmu", "vga_fmu.lib", "vga_fmu.gone")), ("cli", "", ("vga_fmu.cli",)))
    edges, _ = L.import_graph(_package(tmp_path / "a", files))
    assert edges["vga_fmu.lib"] == {} and L.up_imports(edges, layers) == [] and L.cycles(edges) == []
    entry = L.entry_imports(_package(tmp_path / "a", files))
    assert entry["vga_fmu.lib"] == {"vga_fmu.cli": [6]} and entry["vga_fmu.cli"] == {}
    assert L.unknown_imports(entry) == ["vga_fmu.gone -> vga_fmu.moved, line 7"]
    # the same import at module level, or in a guard that is not the module's (inside a function), counts
    for text in ("from vga_fmu.cli import main\n",
                 "def f():\n    if __name__ == '__main__':\n        from vga_fmu.cli import main\n"):
        edges, _ = L.import_graph(_package(tmp_path / str(len(text)), {**files, "lib.py": text}))
        assert L.up_imports(edges, layers) != [] and L.cycles(edges) == [["vga_fmu.cli", "vga_fmu.lib",
                                                                         "vga_fmu.cli"]]


def test_every_entry_point_import_names_a_module_that_exists():
    found = L.unknown_imports(L.entry_imports())
    assert found == [], "entry points importing vga_fmu modules that do not exist:\n" + "\n".join(found)
    # the python -m entries of the library go to their command line in vga_fmu.cli
    entry = L.entry_imports()
    for mod in ("vga_fmu.docgen", "vga_fmu.sweep.report", "vga_fmu.fmi.catalogue", "vga_fmu.fmi.cython_build",
                "vga_fmu.contract",
                "vga_fmu.contract.cli", "vga_fmu.vehicle.ride_design", "vga_fmu.analysis.fullcar_tables",
                "vga_fmu.analysis.fullcar_runs"):
        assert any(t.startswith("vga_fmu.cli.") for t in entry[mod]), mod


def test_a_module_in_two_layers_is_refused():
    with pytest.raises(ValueError, match="vga_fmu.x is in two layers: a and b"):
        L.layer_of((("a", "", ("vga_fmu.x",)), ("b", "", ("vga_fmu.x",))))


def test_an_entry_pkg_star_takes_the_modules_no_entry_names():
    """``pkg.*`` gives its layer to every module under pkg that no entry names (the longest such pkg);
    a module named by an entry keeps that entry's layer, and the reader finds an import up from it."""
    layers = (("low", "", ("vga_fmu.a", "vga_fmu.a.b.*")), ("high", "", ("vga_fmu.a.*", "vga_fmu.a.named")),
              ("top", "", ("vga_fmu.c",)))
    found = L.layer_of(layers, ["vga_fmu.a.new", "vga_fmu.a.b.new", "vga_fmu.a.named", "vga_fmu.a", "vga_fmu.x"])
    assert found == {"vga_fmu.a": 0, "vga_fmu.a.named": 1, "vga_fmu.c": 2, "vga_fmu.a.new": 1, "vga_fmu.a.b.new": 0}
    edges = {"vga_fmu.a.b.new": {"vga_fmu.a.new": [3]}, "vga_fmu.a.new": {}}
    assert L.up_imports(edges, layers) == ["vga_fmu.a.b.new (low) -> vga_fmu.a.new (high), line 3"]
    with pytest.raises(ValueError, match=r"vga_fmu.a.\* is in two layers: low and high"):
        L.layer_of((("low", "", ("vga_fmu.a.*",)), ("high", "", ("vga_fmu.a.*",))))


def test_contributing_names_the_layers_in_order():
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "CONTRIBUTING.md").read_text()
    assert " -> ".join(name for name, _, _ in L.LAYERS) in text


def test_the_components_are_peers_of_one_interface():
    """The master's FMI 2.0, FMI 3.0 and direct components implement the component interface, and none
    is a subclass of another concrete component (shared FMI call code is an abstract helper)."""
    import inspect

    from vga_fmu.cosim.backends import DirectComponent, FmiComponent, FmuComponent
    from vga_fmu.cosim.component import Component
    from vga_fmu.cosim.fmi3 import Fmu3Component

    concrete = (FmuComponent, Fmu3Component, DirectComponent)
    for cls in concrete:
        assert issubclass(cls, Component) and not inspect.isabstract(cls), cls
        assert not [c for c in concrete if c is not cls and issubclass(cls, c)], cls
    assert inspect.isabstract(Component) and inspect.isabstract(FmiComponent)
    calls = {"open", "bind", "prepare", "read_all", "read_pre", "gather", "exchange", "set_inputs", "gs_step",
             "do_step", "set_parameter", "close"}
    assert calls <= {n for n, _ in inspect.getmembers(Component, inspect.isfunction)}
    with pytest.raises(TypeError):
        Component("c", "m", None, {})
