"""``vga-fmu report``: (re)write ``report.html`` of a result folder (:mod:`vga_fmu.report`)."""

from __future__ import annotations

import sys

from ..report import write_report


def cmd_report(args) -> int:
    try:
        path = write_report(args.result_dir)
    except (ValueError, OSError) as e:
        print(f"vga-fmu report: {e}", file=sys.stderr)
        return 2
    print(path)
    return 0


def add_parser(sub) -> None:
    """Register the ``report`` subcommand on an argparse subparsers object."""
    p = sub.add_parser("report", help="(re)write report.html of a result folder (run, sweep or paper)")
    p.add_argument("result_dir", help="a folder written by vga-fmu run, sweep or paper")
    p.set_defaults(func=cmd_report)
