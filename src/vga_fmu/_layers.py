"""The layers of the package, from the ground floor up: a module imports its own layer or below.

Every module of ``vga_fmu`` is in exactly one layer of :data:`LAYERS`. A module
may import (at module level or inside a function) the modules of its own layer
and of the layers below it, never a module of a layer above; there is no import
circle, in any layer; and no module uses another module's private name (one
with a leading underscore, not a dunder). tests/test_layers.py holds all three
on the source, with :func:`import_graph`; ``python -m vga_fmu._layers`` prints
what it finds (CONTRIBUTING.md, "Layers").

A module's ``if __name__ == "__main__":`` block at module level is an entry
point, not part of the module: what it imports (the module's command line in
:mod:`vga_fmu.cli`, the top layer) is no dependency of the module, so neither
an import up nor a circle; it must still name modules that exist
(:func:`entry_imports`).

The command line is the top layer's alone: no module below it imports
:mod:`argparse` or defines an ``add_parser`` (:func:`command_line_outside`); the
library's functions take explicit parameters, never a parsed ``args``.

A new module gets its line here, in the lowest layer whose modules it needs, unless an entry
``package.*`` takes it: a module under that package that no other entry names (a new FMU's
script under ``vga_fmu.fmi.models``, its physics under ``vga_fmu.vehicle``).
Standard library only (read by the test and by nothing else in the package).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

#: (layer name, what it is, its modules), from the ground floor up
LAYERS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("ground", "files, the compiled-module switch, check results, plot style, progress, run reports, "
               "the per-step linear algebra, the end of a process after a fatal FMU", (
        "vga_fmu", "vga_fmu._layers", "vga_fmu.compiled", "vga_fmu.files", "vga_fmu.progress",
        "vga_fmu.checks", "vga_fmu.plotstyle", "vga_fmu.report", "vga_fmu.linear", "vga_fmu.fatal",
    )),
    ("parameters", "the parameters, units and signal tables, the FMI targets", (
        "vga_fmu.parameters", "vga_fmu.fmi", "vga_fmu.fmi.units", "vga_fmu.fmi.target",
    )),
    ("physics", "the actuator's physics, named after the paper's symbols", (
        "vga_fmu.kinematics", "vga_fmu.drive", "vga_fmu.control", "vga_fmu.converter", "vga_fmu.energy",
        "vga_fmu.coupling", "vga_fmu.actuator", "vga_fmu.loops",
    )),
    ("vehicle", "the actuator in a car: quarter and full car, roads, comfort, ride control", (
        "vga_fmu.vehicle", "vga_fmu.vehicle.quarter_car", "vga_fmu.vehicle.full_car",
        "vga_fmu.vehicle.roadgen", "vga_fmu.vehicle.road", "vga_fmu.vehicle.comfort",
        "vga_fmu.vehicle.skyhook", "vga_fmu.vehicle.suspension", "vga_fmu.vehicle.ride_lqr",
        "vga_fmu.vehicle.ride_design", "vga_fmu.vehicle.em_actuator", "vga_fmu.vehicle.force_bandwidth",
        "vga_fmu.vehicle.*",  # a new module of vehicle physics (a new FMU's), not listed above
    )),
    ("fmi", "the FMUs' slave base and slave classes (bundled into the FMUs), the archive checks", (
        "vga_fmu.fmi.exit_guard", "vga_fmu.fmi.slave", "vga_fmu.fmi.archive", "vga_fmu.fmi.models",
        "vga_fmu.fmi.models.*",  # every FMU script, the twelve and the next
    )),
    ("contract", "the published contracts as data: load, hash, generate from a slave class, claim", (
        "vga_fmu.contract", "vga_fmu.contract.interface",
    )),
    ("build", "the FMI 2.0 and 3.0 builders, model descriptions, documentation, Cython, standalone", (
        "vga_fmu.fmi.cython_build", "vga_fmu.fmi.modeldesc", "vga_fmu.fmi.fmudoc",
        "vga_fmu.fmi.build", "vga_fmu.fmi.standalone",
        "vga_fmu.fmi.catalogue",
    )),
    ("cosim", "the co-simulation master", (
        "vga_fmu.cosim", "vga_fmu.cosim.yamlread", "vga_fmu.cosim.interface", "vga_fmu.cosim.spec",
        "vga_fmu.cosim.signals", "vga_fmu.cosim.problems", "vga_fmu.cosim.wirings",
        "vga_fmu.cosim.components", "vga_fmu.cosim.plotspec", "vga_fmu.cosim.overrides",
        "vga_fmu.cosim.expect", "vga_fmu.cosim.sections", "vga_fmu.cosim.scenario",
        "vga_fmu.cosim.algorithm", "vga_fmu.cosim.outdir", "vga_fmu.cosim.component",
        "vga_fmu.cosim.backends", "vga_fmu.cosim.fmi3",
        "vga_fmu.cosim.locate", "vga_fmu.cosim.observers", "vga_fmu.cosim.manipulators", "vga_fmu.cosim.metrics",
        "vga_fmu.cosim.plots", "vga_fmu.cosim.run", "vga_fmu.cosim.clitools", "vga_fmu.cosim.suite",
    )),
    ("applications", "uses of the master: contract checks and hosts, sweeps, SSP, references, the docs' "
                     "generated tables", (
        "vga_fmu.contract.host", "vga_fmu.contract.behaviour", "vga_fmu.contract.cli", "vga_fmu.hostenv",
        "vga_fmu.reference", "vga_fmu.ssp",
        "vga_fmu.sweep", "vga_fmu.sweep.spec", "vga_fmu.sweep.cache", "vga_fmu.sweep.executors",
        "vga_fmu.sweep.ship", "vga_fmu.sweep.plot", "vga_fmu.sweep.points", "vga_fmu.sweep.engine",
        "vga_fmu.sweep.report", "vga_fmu.docgen",
    )),
    ("paper", "the paper's figures and the full-car study through the product (vga-fmu paper)", (
        "vga_fmu.analysis", "vga_fmu.analysis.figures", "vga_fmu.analysis.power", "vga_fmu.analysis.plots",
        "vga_fmu.analysis.paper", "vga_fmu.analysis.fullcar_runs", "vga_fmu.analysis.fullcar_tables",
        "vga_fmu.analysis.ride_limits",
    )),
    ("cli", "the command line: the vga-fmu command and the python -m entries, each command's argparse", (
        "vga_fmu.cli", "vga_fmu.cli.__main__", "vga_fmu.cli.build", "vga_fmu.cli.cosim", "vga_fmu.cli.test",
        "vga_fmu.cli.check", "vga_fmu.cli.sweep", "vga_fmu.cli.paper", "vga_fmu.cli.ssp", "vga_fmu.cli.hostenv",
        "vga_fmu.cli.reference", "vga_fmu.cli.report", "vga_fmu.cli.contract", "vga_fmu.cli.docgen",
        "vga_fmu.cli.catalogue", "vga_fmu.cli.cython_build", "vga_fmu.cli.ride_design", "vga_fmu.cli.fullcar",
        "vga_fmu.__main__", "vga_fmu.contract.__main__",
    )),
)

PACKAGE = "vga_fmu"
SOURCE = Path(__file__).resolve().parent


def layer_of(layers=LAYERS, names=()) -> dict[str, int]:
    """Module name -> index of its layer in ``layers`` (ValueError for a module in two layers): every
    module named in ``layers``, and each of ``names`` that none names but an entry ``package.*`` takes
    (the longest such package)."""
    out: dict[str, int] = {}
    wild: dict[str, int] = {}
    for i, (name, _what, modules) in enumerate(layers):
        for m in modules:
            seen = wild if m.endswith(".*") else out
            key = m[:-1] if m.endswith(".*") else m  # "pkg.*" -> "pkg."
            if key in seen:
                raise ValueError(f"{m} is in two layers: {layers[seen[key]][0]} and {name}")
            seen[key] = i
    for m in names:
        if m not in out:
            prefix = max((p for p in wild if m.startswith(p)), key=len, default=None)
            if prefix is not None:
                out[m] = wild[prefix]
    return out


def modules(source: Path = SOURCE) -> dict[str, Path]:
    """Module name -> file of every module of the package's source tree."""
    out = {}
    for path in sorted(source.rglob("*.py")):
        parts = list(path.relative_to(source.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _absolute(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    if node.level - 1 >= len(base):  # beyond the top-level package: an import error, reported as such
        return f"{PACKAGE}.<{'.' * node.level}{node.module or ''} beyond the package>"
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _main_guard(node) -> bool:
    """``if __name__ == "__main__":`` (either way round)."""
    if not (isinstance(node, ast.If) and isinstance(node.test, ast.Compare) and len(node.test.ops) == 1
            and isinstance(node.test.ops[0], ast.Eq)):
        return False
    sides = [node.test.left, node.test.comparators[0]]
    return (any(isinstance(x, ast.Name) and x.id == "__name__" for x in sides)
            and any(isinstance(x, ast.Constant) and x.value == "__main__" for x in sides))


def import_graph(source: Path = SOURCE):
    """The package's imports, read from the source with :mod:`ast` (module level and inside functions,
    relative imports resolved).

    Returns ``(edges, private)``: ``edges`` maps each module to ``{imported module: [line, ...]}``
    (``from a import b`` is an import of ``a.b`` when that is a module, of ``a`` otherwise);
    ``private`` lists ``(module, line, "other.module._name")`` for each use of another module's
    private name, by ``from other import _name`` or by ``other._name`` on an imported module.
    The imports of a module-level ``if __name__ == "__main__":`` block are not among ``edges``
    (:func:`entry_imports`).
    """
    edges, _entry, private = _read(source)
    return edges, private


def entry_imports(source: Path = SOURCE) -> dict[str, dict[str, list[int]]]:
    """The imports of each module's ``if __name__ == "__main__":`` block (its entry point), as
    :func:`import_graph`'s ``edges``: module -> ``{imported module: [line, ...]}``."""
    return _read(source)[1]


def _read(source: Path):
    mods = modules(source)
    edges: dict[str, dict[str, list[int]]] = {m: {} for m in mods}
    entry: dict[str, dict[str, list[int]]] = {m: {} for m in mods}
    private: list[tuple[str, int, str]] = []
    for mod, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        is_package = path.name == "__init__.py"
        bound: dict[str, str] = {}  # local name -> vga_fmu module it is bound to
        guarded = {id(n) for top in tree.body if _main_guard(top) for n in ast.walk(top)}

        def add(target: str, node: ast.stmt) -> None:
            if target != mod:  # a main guard's import is the entry point's, not the module's
                (entry if id(node) in guarded else edges)[mod].setdefault(target, []).append(node.lineno)

        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name == PACKAGE or a.name.startswith(PACKAGE + "."):
                        add(a.name, node)
                        if a.asname:
                            bound[a.asname] = a.name
                        else:
                            bound.setdefault(PACKAGE, PACKAGE)
            elif isinstance(node, ast.ImportFrom):
                base = _absolute(mod, is_package, node)
                if not (base == PACKAGE or base.startswith(PACKAGE + ".")):
                    continue
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    if sub in mods:
                        add(sub, node)
                        bound[a.asname or a.name] = sub
                        if _private(a.name):
                            private.append((mod, node.lineno, sub))
                    else:
                        add(base, node)
                        if _private(a.name) and base != mod:
                            private.append((mod, node.lineno, f"{base}.{a.name}"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _private(node.attr):
                owner = _dotted(node.value, bound)
                if owner is not None and owner != mod and owner in mods:
                    private.append((mod, node.lineno, f"{owner}.{node.attr}"))
    return edges, entry, private


def _dotted(node, bound: dict[str, str]) -> str | None:
    """The vga_fmu module an expression ``a.b.c`` names, through the names bound by imports."""
    if isinstance(node, ast.Name):
        return bound.get(node.id)
    if isinstance(node, ast.Attribute):
        owner = _dotted(node.value, bound)
        return None if owner is None else f"{owner}.{node.attr}"
    return None


def cycles(edges: dict[str, dict[str, list[int]]]) -> list[list[str]]:
    """Each import circle as a chain ``[a, b, ..., a]``: one per strongly connected component
    of more than one module (Tarjan), the shortest circle through its first module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    comps: list[list[str]] = []

    def visit(v: str) -> None:  # the package's graph is shallow: recursion is fine
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, {}):
            if w not in edges:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    out = []
    for comp in comps:
        inside = set(comp)
        start = comp[0]
        prev = {start: None}
        queue = [start]
        chain = None
        while queue and chain is None:  # breadth first: the shortest way back to start
            v = queue.pop(0)
            for w in sorted(edges[v]):
                if w == start:
                    chain = [start]
                    while v is not None:
                        chain.insert(1, v)
                        v = prev[v]
                    chain = chain[1:] + [start]
                    break
                if w in inside and w not in prev:
                    prev[w] = v
                    queue.append(w)
        out.append(chain)
    return out


def unknown_imports(edges: dict[str, dict[str, list[int]]]) -> list[str]:
    """Each import of a ``vga_fmu`` module that does not exist (moved or renamed), as ``"a -> b, line N"``
    (of :func:`import_graph`'s ``edges`` or of :func:`entry_imports`)."""
    return [f"{mod} -> {target}, line {lines[0]}" for mod in sorted(edges)
            for target, lines in sorted(edges[mod].items()) if target not in edges]


def command_line_outside(source: Path = SOURCE, layers=LAYERS) -> list[str]:
    """Each import of argparse, and each function ``add_parser``, in a module not in the top layer
    (the command line), as ``"module, line N: what"``; a module in no layer counts as outside."""
    top = set(layers[-1][2])
    out = []
    for mod, path in modules(source).items():
        if mod in top:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import) and any(a.name.split(".")[0] == "argparse" for a in node.names):
                out.append(f"{mod}, line {node.lineno}: import argparse")
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").split(".")[0] \
                    == "argparse":
                out.append(f"{mod}, line {node.lineno}: from argparse import")
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == "add_parser":
                out.append(f"{mod}, line {node.lineno}: def add_parser")
    return sorted(out)


def up_imports(edges: dict[str, dict[str, list[int]]], layers=LAYERS) -> list[str]:
    """Each import of a module in a higher layer, as ``"a (layer) -> b (layer), line N"``."""
    layer = layer_of(layers, edges)
    out = []
    for mod in sorted(edges):
        for target, lines in sorted(edges[mod].items()):
            if target in layer and mod in layer and layer[target] > layer[mod]:
                out.append(f"{mod} ({layers[layer[mod]][0]}) -> {target} ({layers[layer[target]][0]}), "
                           f"line {lines[0]}")
    return out


def main() -> int:
    edges, private = import_graph()
    layer = layer_of(LAYERS, edges)
    missing = sorted(set(edges) - set(layer))
    gone = sorted(set(layer) - set(edges))
    found = {
        "modules in no layer": missing,
        "layer entries without a module": gone,
        "imports of modules that do not exist": unknown_imports(edges) + unknown_imports(entry_imports()),
        "import circles": [" -> ".join(c) for c in cycles(edges)],
        "imports up the layers": up_imports(edges),
        "private names of other modules": [f"{m}, line {n}: {name}" for m, n, name in sorted(private)],
        "command-line code below the cli layer": command_line_outside(),
    }
    for what, items in found.items():
        print(f"{what}: {len(items)}")
        for item in items:
            print(f"  {item}")
    return 1 if any(found.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
