"""``vga-fmu host-env``: what each kind of host needs to load these FMUs (:mod:`vga_fmu.hostenv`)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..checks import exit_status, format_line, summary_line
from ..hostenv import check_c_host, host_environment, interpreter_facts, is_standalone, report


def cmd_host_env(args) -> int:
    """``vga-fmu host-env [--python PY] [--check]``: exit 0 (printed; checks passed), 1 (a check
    failed), 2 (the interpreter cannot host the FMUs)."""
    try:
        facts = interpreter_facts(args.python)
        lines = report(facts)
    except (OSError, ValueError) as e:
        print(f"host-env: {e}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    if not args.check:
        return 0
    fmu = Path(args.fmu) if args.fmu else None
    if fmu is None:
        from ..fmi.build import build_all

        fmu = Path(build_all(Path(args.fmu_dir), ["VgaActuator"], progress=lambda m: print(m, file=sys.stderr))[0])
    from ..fmi.archive import ArchiveError, check_archive

    try:
        check_archive(fmu)  # refused before anything reads or loads it
    except ArchiveError as e:
        print(f"host-env: {e}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    results = check_c_host({} if is_standalone(fmu) else host_environment(facts), fmu)
    for r in results:
        print(format_line(r))
    print(summary_line(results, time.perf_counter() - t0))
    return exit_status(results)


def add_parser(sub) -> None:
    """Add ``host-env`` to the ``vga-fmu`` subcommands."""
    p = sub.add_parser("host-env", help="print what each kind of host (standalone FMUs, a tool with its own "
                                        "Python, a C tool such as Simulink or CarMaker) needs to load these "
                                        "FMUs; --check loads one")
    p.add_argument("--python", default=None, help="the interpreter the host should use (default: this one)")
    p.add_argument("--check", action="store_true",
                   help="load VgaActuator.fmu through the C host (tests/c_host/host.c) with that environment "
                        "(a standalone one with none)")
    p.add_argument("--fmu", default=None, help="the VgaActuator.fmu to check (default: built in --fmu-dir)")
    p.add_argument("--fmu-dir", default="fmus", help="folder of the built FMUs (default: fmus)")
    p.set_defaults(func=cmd_host_env)
