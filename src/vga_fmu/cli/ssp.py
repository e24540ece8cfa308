"""``vga-fmu export-ssp``: a scenario as an SSP 1.0 package (:mod:`vga_fmu.ssp`)."""

from __future__ import annotations

import sys


def cmd_export_ssp(args) -> int:
    """``vga-fmu export-ssp SCENARIO -o system.ssp``; exit 0 written, 2 malformed or not exportable."""
    from ..cosim.clitools import parse_sets
    from ..cosim.scenario import ScenarioError
    from ..files import OutputFileError
    from ..ssp import SspExportError, check_ssp, export_ssp

    try:
        res = export_ssp(args.scenario, args.out, overrides=parse_sets(args.set), fmu_dir=args.fmu_dir,
                         progress=lambda msg: print(msg, file=sys.stderr))
    except (ScenarioError, SspExportError, OutputFileError) as e:
        print(e, file=sys.stderr)
        print("nothing written", file=sys.stderr)
        return 2
    problems = check_ssp(res.path)
    print(f"wrote {res.path}: {len(res.components)} components "
          f"({', '.join(f'{n} = {f}' for n, f in res.components.items())})")
    for ref, road in res.roads.items():
        print(f"  {ref} <- {road}.z_r (RoadProfile FMU: the scenario's road signal)")
    for ref, value in res.start_values.items():
        print(f"  {ref} = {value:g} (constant input: start value in the .ssv)")
    for note in res.notes:
        print(f"  note: {note}")
    for p in problems:  # pragma: no cover - a bug of the exporter
        print(f"  problem: {p}", file=sys.stderr)
    return 1 if problems else 0


def add_parser(sub) -> None:
    """Add ``export-ssp`` to the ``vga-fmu`` subcommands."""
    e = sub.add_parser("export-ssp", help="write a scenario as an SSP 1.0 package for third-party masters")
    e.add_argument("scenario", help="scenario YAML file (docs/scenarios.md)")
    e.add_argument("-o", "--out", required=True, help="the .ssp file to write")
    e.add_argument("-s", "--set", action="append", metavar="KEY=VALUE",
                   help="override, e.g. simulation.stop_time=1 (repeatable)")
    e.add_argument("--fmu-dir", default=None, help="folder of the contract FMUs (default: ./fmus)")
    e.set_defaults(func=cmd_export_ssp)
