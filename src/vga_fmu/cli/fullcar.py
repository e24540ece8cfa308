"""``python -m vga_fmu.analysis.fullcar_runs`` and ``python -m vga_fmu.analysis.fullcar_tables``: the
full-car study's runs and the tables of docs/full-vehicle.md generated from them."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..analysis import fullcar_tables as T


def runs_main(argv=None) -> int:
    """``python -m vga_fmu.analysis.fullcar_runs``: make the full-car study's runs (missing ones, or all)."""
    from ..analysis import fullcar_runs

    ap = argparse.ArgumentParser(description=fullcar_runs.__doc__.splitlines()[0])
    ap.add_argument("keys", nargs="*", help="runs (default: all)")
    ap.add_argument("--results", type=Path, default=Path("results") / "docs_full_vehicle")
    ap.add_argument("--fresh", action="store_true")
    a = ap.parse_args(argv)
    fullcar_runs.ensure(a.results, a.keys or None, fresh=a.fresh)
    return 0


def tables_main(argv=None) -> int:
    """``python -m vga_fmu.analysis.fullcar_tables``: the generated tables of docs/full-vehicle.md."""
    ap = argparse.ArgumentParser(description=T.__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="do not write; exit 1 if a table differs")
    ap.add_argument("--results", type=Path, default=None,
                    help="folder of the runs to reuse (missing ones are run); default: run all afresh "
                         "into results/docs_full_vehicle")
    ap.add_argument("--doc", type=Path, default=T.DOC)
    ap.add_argument("--map", type=Path, default=None, metavar="SWEEP_CSV",
                    help="the map's sweep.csv (vga-fmu sweep sweeps/full_car_map.yaml): its tables too")
    a = ap.parse_args(argv)
    results = a.results or Path("results") / "docs_full_vehicle"
    R = T.load(results, fresh=a.results is None)
    tables = T.generate(R, a.map)
    if T.hold_default() and T.hold_cost(R) > 0.01:  # the rule the default follows (section 11)
        print(f"the VGA's hold is on by default but costs {100 * T.hold_cost(R):.2f} % (> 1 %) of seat Wk or bus "
              "power on the map's roads: switch its default off (VgaActuator.BOOLEANS)", file=sys.stderr)
        return 1
    text = a.doc.read_text()
    new, found = T.rewrite(text, tables)
    missing = sorted(set(tables) - set(found))
    if missing:
        print(f"{a.doc}: no generated block for {', '.join(missing)}", file=sys.stderr)
        return 1
    if a.check:
        if new != text:
            import difflib

            sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), new.splitlines(True),
                                                       str(a.doc), "generated"))
            print(f"{a.doc}: tables differ from the runs (python -m vga_fmu.analysis.fullcar_tables)",
                  file=sys.stderr)
            return 1
        print(f"{a.doc}: {len(found)} tables equal the runs")
        return 0
    if new != text:
        from ..files import write_text_atomic

        write_text_atomic(a.doc, new)
    print(f"{a.doc}: {len(found)} tables written from {results}")
    return 0
