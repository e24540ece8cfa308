"""``python -m vga_fmu.fmi.catalogue``: write, check or print docs/fmus.md (:mod:`vga_fmu.fmi.catalogue`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..files import write_text_atomic
from ..fmi import catalogue


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m vga_fmu.fmi.catalogue", description=catalogue.__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", action="store_true", help="write the catalogue file")
    g.add_argument("--check", action="store_true", help="exit 1 if the catalogue file is stale")
    ap.add_argument("--path", type=Path, default=catalogue.DEFAULT_PATH,
                    help="the catalogue file (default: docs/fmus.md)")
    args = ap.parse_args(argv)
    text = catalogue.render()
    if args.write:
        print(f"wrote {write_text_atomic(args.path, text)}")  # whole or not at all
        return 0
    if args.check:
        current = args.path.read_text(encoding="utf-8") if args.path.is_file() else None
        if current != text:
            print(f"{args.path} is stale: run python -m vga_fmu.docgen --write", file=sys.stderr)
            return 1
        print(f"{args.path} is up to date")
        return 0
    sys.stdout.write(text)
    return 0
