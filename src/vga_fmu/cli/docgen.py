"""``python -m vga_fmu.docgen``: write or check docs/fmus.md and the docs' generated blocks (:mod:`vga_fmu.docgen`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import docgen
from ..files import write_text_atomic
from ..fmi import catalogue


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m vga_fmu.docgen", description=docgen.__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write", action="store_true", help="write docs/fmus.md and every generated block")
    g.add_argument("--check", action="store_true", help="exit 1 if any of them is stale")
    ap.add_argument("--docs", type=Path, default=docgen.DEFAULT_DOCS, help="the docs folder (default: docs/)")
    args = ap.parse_args(argv)
    fmus = args.docs / catalogue.DEFAULT_PATH.name
    try:
        blocks = {p: t for p, t in docgen.pages(args.docs).items() if p.name != fmus.name}
    except ValueError as e:
        print(f"python -m vga_fmu.docgen: {e}", file=sys.stderr)
        return 2
    wanted = [(fmus, catalogue.render())] + [(p, g) for p, (_, g) in blocks.items()]
    if args.write:
        for path, new in wanted:
            print(f"wrote {write_text_atomic(path, new)}")  # whole or not at all
        return 0
    stale = [p for p, new in wanted if (p.read_text(encoding="utf-8") if p.is_file() else None) != new]
    for path in stale:
        print(f"{path} is stale: run python -m vga_fmu.docgen --write", file=sys.stderr)
    if stale:
        return 1
    print(f"{fmus.name} and the generated blocks of {len(blocks)} page(s) are up to date")
    return 0
