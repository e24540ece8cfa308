"""``vga-fmu paper``: regenerate the paper's figures (:mod:`vga_fmu.analysis.paper`)."""

from __future__ import annotations

import sys


def cmd_paper(args) -> int:
    from ..analysis.paper import FIGURES, write_paper
    from ..sweep import OutputError

    figs = FIGURES if not args.only else tuple(s.strip().lstrip("fig") for s in args.only.split(","))
    unknown = [f for f in figs if f not in FIGURES]
    if unknown:
        print(f"unknown figure(s) {', '.join(unknown)}; known: {', '.join(FIGURES)}", file=sys.stderr)
        return 2
    try:
        res = write_paper(args.out, figs, workers=args.workers, dask=args.dask, fig12_sweep=args.fig12_sweep)
    except KeyboardInterrupt:
        print("\ninterrupted: finished Fig. 12 points stay cached; run the same command again to resume",
              file=sys.stderr)
        return 130
    except OutputError as e:  # the Fig. 12 sweep folder holds another sweep, or one is writing it now
        print(f"vga-fmu paper: --out: {e}", file=sys.stderr)
        return 2
    for p in res["files"]:
        print(p)
    return 0


def add_parser(sub) -> None:
    """Register the ``paper`` subcommand on an argparse subparsers object."""
    p = sub.add_parser("paper", help="regenerate the paper's Figs. 4, 5, 6, 7, 11, 12 (PNG + CSV)")
    p.add_argument("-o", "--out", default="results/paper", help="output folder (default: results/paper)")
    p.add_argument("--only", default=None, help="comma-separated figures, e.g. 4,7,12 (default: all)")
    p.add_argument("-w", "--workers", type=int, default=None,
                   help="local worker processes for the Fig. 12 sweep (default: number of CPUs)")
    p.add_argument("--dask", default=None, metavar="SCHEDULER_ADDRESS",
                   help="run the Fig. 12 sweep on this Dask distributed scheduler")
    p.add_argument("--fig12-sweep", default=None, metavar="SWEEP.yaml",
                   help="sweep file for Fig. 12 (default: sweeps/fig12_power.yaml)")
    p.set_defaults(func=cmd_paper)
