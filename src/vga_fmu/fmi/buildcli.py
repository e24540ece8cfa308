"""``vga-fmu build`` (and build_fmus.py): build the FMUs, FMI 2.0 (:mod:`.build`) or FMI 3.0
(:mod:`.build3`), then validate them with fmpy."""

from __future__ import annotations

import sys

from .build import DEFAULT_OUT, build_all, describe, validate_built


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description="Build the vga-fmu FMUs")
    ap.add_argument("names", nargs="*", help="FMU contract names (default: all)")
    ap.add_argument("-o", "--out", default=None,
                    help="output folder: the FMUs are written into it (default: ./fmus, with --fmi 3 ./fmus/fmi3)")
    ap.add_argument("-f", "--force", action="store_true", help="rebuild even if up to date")
    ap.add_argument("--no-validate", action="store_true", help="skip fmpy validation")
    ap.add_argument("--fmi", choices=("2", "3"), default="2",
                    help="FMI version: 2 (default) or 3 (FMI 3.0 from the same definitions; vga_fmu.fmi.build3)")
    ap.add_argument("-q", "--quiet", action="store_true", help="print only problems and the last line")
    ap.add_argument("-v", "--verbose", action="store_true",
                    help="also each FMU's size, SHA-256, FMI version, per-step code and validation problems")
    args = ap.parse_args(argv)
    from .models import FMU_MODULES

    unknown = [n for n in args.names if n not in FMU_MODULES]
    if unknown:  # refused before anything is built, in one line
        print(f"vga-fmu build: unknown FMU name(s) {', '.join(unknown)}; known: {', '.join(FMU_MODULES)}",
              file=sys.stderr)
        return 2
    say = (lambda _msg: None) if args.quiet else print
    if args.fmi == "3":
        from .build3 import build_all as build_all3, default_out

        paths = build_all3(args.out if args.out is not None else default_out(), args.names or None, args.force,
                           progress=say)
    else:
        paths = build_all(args.out if args.out is not None else DEFAULT_OUT, args.names or None, args.force,
                          progress=say)
    if not args.no_validate:
        return validate_built(paths, args.verbose)
    if args.verbose:
        for p in paths:
            print(describe(p))
    return 0
