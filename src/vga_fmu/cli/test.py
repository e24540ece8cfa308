"""``vga-fmu test``: run scenarios with an ``expect:`` section and report every expectation, over
:mod:`vga_fmu.cosim.suite` (exit 0 all held, 1 one failed, 2 a scenario could not be read)."""

from __future__ import annotations

import sys

from ..cosim.suite import EXIT_UNCHECKABLE, run_all
from . import cosim


def cmd_test(args) -> int:
    from ..cosim.clitools import interruptible, parse_sets
    from ..cosim.problems import ScenarioError

    try:
        overrides = parse_sets(args.set, "vga-fmu test")
    except ScenarioError as e:
        print(e, file=sys.stderr)
        return EXIT_UNCHECKABLE
    return interruptible("test", lambda: _test(args, overrides))


def _test(args, overrides) -> int:
    from ..checks import output_file_problem, write_junit

    why = output_file_problem(args.junit) if args.junit else None
    if why:  # refused before any scenario runs, not after (a folder or a device is never replaced)
        print(f"vga-fmu test: {why}", file=sys.stderr)
        return EXIT_UNCHECKABLE
    reports, status = run_all(args.paths, backend=args.backend, overrides=overrides, out=args.out,
                              fmu_dir=args.fmu_dir, plots=not args.no_plots and args.out is not None,
                              quiet=args.quiet, verbose=args.verbose)
    if args.junit:
        print(f"wrote {write_junit(args.junit, [(rep.name, rep.results) for rep in reports])}")
    return status


def add_parser(sub) -> None:
    """Add ``test`` to the ``vga-fmu`` subcommands."""
    t = sub.add_parser("test", help="run scenarios (files or folders) and check their expect: sections",
                       description="Run each scenario with an expect: section and report every expectation "
                                   "(exit 0 all held, 1 one failed, 2 a scenario could not be read).")
    t.add_argument("paths", nargs="+", metavar="PATH", help="scenario YAML files or folders of them")
    t.add_argument("--junit", metavar="FILE", help="write a JUnit XML report (one testsuite per scenario)")
    t.add_argument("-o", "--out", metavar="DIR",
                   help="also write each scenario's results to DIR/<file name>/ (default: write none)")
    cosim.add_run_options(t, set_help="override applied to every scenario, e.g. simulation.stop_time=0.4 "
                                      "(repeatable)", plots_help="with --out: write no PNG plots")
    t.set_defaults(func=cmd_test)
