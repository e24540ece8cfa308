"""``vga-fmu reference`` and ``vga-fmu compare``: cross-check files (:mod:`vga_fmu.reference`)."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..reference import MARKER, ReferenceError, compare_files, write_reference


def _print_results(results, seconds: float | None = None) -> int:
    from ..checks import exit_status, format_line, summary_line

    for r in results:
        print(f"  {format_line(r)}")
    print(summary_line(results, seconds))
    return exit_status(results)


def cmd_reference(args) -> int:
    from ..cosim.outdir import OutputError, check_marked_folder, write_marker
    from ..files import OutputFileError

    try:  # an empty or new folder, or one this command wrote: never over a user's own files
        written = check_marked_folder(args.out, MARKER, "vga-fmu reference")
    except OutputError as e:
        print(f"vga-fmu reference: {e}", file=sys.stderr)
        return 2
    status = 0
    for fmu in args.fmus:
        try:
            files = write_reference(fmu, args.out)
            written |= {f.name for f in files}
            write_marker(args.out, MARKER, "vga-fmu reference", written)
        except (ReferenceError, OutputFileError) as e:
            print(f"vga-fmu reference: {e}", file=sys.stderr)
            status = 2
            continue
        except Exception as e:  # the FMU refused a call while the reference ran
            print(f"vga-fmu reference: {fmu}: the run failed: {type(e).__name__}: {e}",
                  file=sys.stderr)
            status = 1
            continue
        print(f"{fmu}: wrote {', '.join(str(f) for f in files)}")
    return status


def cmd_compare(args) -> int:
    from ..checks import write_junit

    t0 = time.perf_counter()
    try:
        results = compare_files(args.result, args.reference, opt=args.opt, rel_tol=args.rel_tol,
                                abs_tol=args.abs_tol)
    except ReferenceError as e:
        print(f"vga-fmu compare: {e}", file=sys.stderr)
        return 2
    print(f"{args.result} against {args.reference}")
    status = _print_results(results, time.perf_counter() - t0)
    if args.junit:
        print(f"wrote {write_junit(args.junit, [(Path(args.reference).stem, results)])}")
    return status


def add_parser(sub) -> None:
    """Add ``reference`` and ``compare`` to the ``vga-fmu`` subcommands."""
    r = sub.add_parser("reference", help="write cross-check reference results (_in.csv, _ref.csv, _ref.opt, "
                                         "README) for FMUs")
    r.add_argument("fmus", nargs="+", metavar="FMU", help="FMI 2.0 co-simulation FMUs")
    r.add_argument("-o", "--out", required=True, metavar="DIR", help="folder for the files (flat)")
    r.set_defaults(func=cmd_reference)
    c = sub.add_parser("compare", help="compare a result CSV with a cross-check reference (exit 0 / 1)")
    c.add_argument("result", help="your tool's result CSV: time first, columns named as the variables")
    c.add_argument("reference", help="DIR/<Model>_ref.csv")
    c.add_argument("--opt", help="options file (default: <Model>_ref.opt beside the reference)")
    c.add_argument("--rel-tol", type=float, help="RelTol instead of the options file's")
    c.add_argument("--abs-tol", type=float, help="AbsTol instead of the options file's")
    c.add_argument("--junit", metavar="FILE", help="write a JUnit XML report")
    c.set_defaults(func=cmd_compare)
