"""``python -m vga_fmu.contract``: regenerate the published FMU contracts (:mod:`vga_fmu.contract`)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..contract import DATA_DIR, contract_text, generate, publish


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m vga_fmu.contract",
                                 description="Regenerate the published FMU contracts from the slave classes.")
    ap.add_argument("names", nargs="*", help="contract names (default: every FMU of the package)")
    ap.add_argument("--write", action="store_true", help=f"write the contracts into {DATA_DIR}")
    ap.add_argument("--bump", action="store_true",
                    help="publish a changed interface under a new version (minor: additions only; else major)")
    ap.add_argument("--out", default=str(DATA_DIR), help="folder of the contract data (default: the package's)")
    args = ap.parse_args(argv)
    from ..fmi.models import FMU_MODULES

    out_dir = Path(args.out)
    stale = 0
    for name in args.names or list(FMU_MODULES):
        path = out_dir / f"{name}.json"
        old = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None
        try:
            contract, what = publish(generate(name), old, args.bump)
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
        changed = old is None or contract_text(contract) != contract_text(old)
        if args.write and changed:
            from ..files import write_text_atomic

            out_dir.mkdir(parents=True, exist_ok=True)
            write_text_atomic(path, contract_text(contract))
            print(f"{name}: {what}: wrote {path}")
        else:
            stale += changed
            print(f"{name}: {what}{' (the data differs: run with --write)' if changed else ''}")
    return 1 if stale and not args.write else 0
