"""``vga-fmu build`` (and build_fmus.py): build the FMUs, FMI 2.0 (:mod:`vga_fmu.fmi.build`) or FMI 3.0
(the same builder, :func:`vga_fmu.fmi.build.build_all` with ``fmi=3``), ordinary or standalone (:mod:`vga_fmu.fmi.standalone`), then validate
them with fmpy."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def cmd_build(args) -> int:
    if args.standalone:
        return standalone_main(list(args.names) + (["--out", args.out] if args.out else []) + ["--fmi", args.fmi]
                               + (["--force"] if args.force else []) + (["--verbose"] if args.verbose else []))

    argv = (list(args.names) + (["--out", args.out] if args.out else []) + ["--fmi", args.fmi]
            + (["--force"] if args.force else []) + (["--quiet"] if args.quiet else [])
            + (["--verbose"] if args.verbose else []))
    return main(argv)


def add_parser(sub) -> None:
    """Add ``build`` to the ``vga-fmu`` subcommands."""
    b = sub.add_parser("build", help="build (missing or stale) FMUs into a folder and validate them")
    b.add_argument("names", nargs="*", help="FMU contract names (default: all)")
    b.add_argument("-o", "--out", default=None,
                   help="output folder, the FMUs written into it (default: fmus; with --fmi 3: fmus/fmi3)")
    b.add_argument("-f", "--force", action="store_true", help="rebuild even if up to date")
    b.add_argument("--fmi", choices=("2", "3"), default="2", help="FMI version: 2 (default) or 3")
    b.add_argument("--standalone", action="store_true",
                   help="FMUs that carry their own Python runtime, for hosts without Python "
                        "(default folder: fmus/standalone, with --fmi 3: fmus/fmi3/standalone)")
    b.add_argument("-q", "--quiet", action="store_true", help="print only problems and the last line")
    b.add_argument("-v", "--verbose", action="store_true",
                   help="also each FMU's size, SHA-256, FMI version, per-step code and validation problems")
    b.set_defaults(func=cmd_build)


def main(argv=None) -> int:
    """build_fmus.py: build the ordinary FMUs, then validate them (``--no-validate``: do not)."""
    from ..fmi.build import DEFAULT_OUT, build_all, describe, validate_built

    ap = argparse.ArgumentParser(description="Build the vga-fmu FMUs")
    ap.add_argument("names", nargs="*", help="FMU contract names (default: all)")
    ap.add_argument("-o", "--out", default=None,
                    help="output folder: the FMUs are written into it (default: ./fmus, with --fmi 3 ./fmus/fmi3)")
    ap.add_argument("-f", "--force", action="store_true", help="rebuild even if up to date")
    ap.add_argument("--no-validate", action="store_true", help="skip fmpy validation")
    ap.add_argument("--fmi", choices=("2", "3"), default="2",
                    help="FMI version: 2 (default) or 3 (FMI 3.0 from the same definitions)")
    ap.add_argument("-q", "--quiet", action="store_true", help="print only problems and the last line")
    ap.add_argument("-v", "--verbose", action="store_true",
                    help="also each FMU's size, SHA-256, FMI version, per-step code and validation problems")
    args = ap.parse_args(argv)
    from ..fmi.models import FMU_MODULES

    unknown = [n for n in args.names if n not in FMU_MODULES]
    if unknown:  # refused before anything is built, in one line
        print(f"vga-fmu build: unknown FMU name(s) {', '.join(unknown)}; known: {', '.join(FMU_MODULES)}",
              file=sys.stderr)
        return 2
    say = (lambda _msg: None) if args.quiet else print
    if args.fmi == "3":
        from ..fmi.build import default_out

        paths = build_all(args.out if args.out is not None else default_out(3), args.names or None, args.force,
                          progress=say, fmi=3)
    else:
        paths = build_all(args.out if args.out is not None else DEFAULT_OUT, args.names or None, args.force,
                          progress=say)
    if not args.no_validate:
        return validate_built(paths, args.verbose)
    if args.verbose:
        for p in paths:
            print(describe(p))
    return 0


def standalone_main(argv=None) -> int:
    """``vga-fmu build --standalone``: build, then validate with fmpy; 1 on a problem, 2 if it cannot build."""
    from ..fmi.build import validate_built
    from ..fmi.standalone import StandaloneError, build_all, default_out

    ap = argparse.ArgumentParser(description="Build standalone vga-fmu FMUs (own Python runtime)")
    ap.add_argument("names", nargs="*")
    ap.add_argument("-o", "--out", default=None,
                    help="output folder, the FMUs written into it (default: fmus/standalone, with --fmi 3: "
                         "fmus/fmi3/standalone)")
    ap.add_argument("--fmi", choices=("2", "3"), default="2")
    ap.add_argument("-f", "--force", action="store_true", help="rebuild the ordinary FMUs too")
    ap.add_argument("-v", "--verbose", action="store_true",
                    help="also each FMU's size, SHA-256, FMI version, per-step code and validation problems")
    args = ap.parse_args(argv)
    ordinary = Path("fmus") / "fmi3" if args.fmi == "3" else Path("fmus")  # the ordinary builds they come from
    out = Path(args.out) if args.out is not None else default_out(ordinary)
    try:
        paths = build_all(out, args.names or None, args.force, ordinary_dir=ordinary, fmi=args.fmi)
    except (StandaloneError, ValueError) as e:
        print(f"vga-fmu build --standalone: {e}", file=sys.stderr)
        return 2
    return validate_built(paths, args.verbose, "standalone FMU(s)")
