"""``vga-fmu check FMU [FMU ...]``: FMUs against their published contract, each in a process of its own
(:mod:`vga_fmu.contract.cli`), and that child's own command line (:func:`child_main`).

Exit status: 0 when every check passed (or was skipped), 1 when one failed or could not be carried
out (or timed out), 2 when an FMU cannot be checked at all or the command cannot run. docs/contract.md.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time

from ..checks import (EXIT_FAIL, EXIT_PASS, EXIT_UNCHECKABLE, CheckResult, exit_status, format_line,
                      output_file_problem, summary_line, write_junit)
from ..contract.cli import CHECK_TIMEOUT, FMU_TIMEOUT, check_in_child, run_child, sandbox_argv
from ..contract.host import NotCheckable


def child_main(argv) -> int:
    """``python -m vga_fmu.contract.cli FMU --events FILE ...``: the child :func:`check_in_child` starts."""
    ap = argparse.ArgumentParser()
    ap.add_argument("fmu")
    ap.add_argument("--events", required=True)
    ap.add_argument("--contract")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--reference")
    ap.add_argument("--only", type=json.loads, help="JSON list of the planned checks to run (default: all)")
    a = ap.parse_args(argv)
    return run_child(a.fmu, a.events, contract=a.contract, quick=a.quick, reference=a.reference, only=a.only)


def print_fmu(path, contract, claimed, results, seconds, verbose) -> None:
    print(f"== {path}")
    for r in results:
        if verbose or r.status in ("fail", "error"):
            print(format_line(r))
    print(f"contract {contract['modelName']} {contract['version']} ({contract['interface_hash'][:19]}); "
          f"the FMU claims {claimed or 'no contract version'}: {summary_line(results, seconds)}")


def cmd_check(args) -> int:
    check_timeout, fmu_timeout = args.timeout, args.fmu_timeout
    for name, v in (("--timeout", check_timeout), ("--fmu-timeout", fmu_timeout)):
        if not (v > 0 and v < 1e7):
            print(f"vga-fmu check: {name} {v:g}: give a number of seconds above 0", file=sys.stderr)
            return EXIT_UNCHECKABLE
    if args.junit:
        why = output_file_problem(args.junit)
        if why:
            print(f"vga-fmu check: --junit {why}", file=sys.stderr)
            return EXIT_UNCHECKABLE
    if args.sandbox:
        try:
            sandbox_argv(tempfile.gettempdir())
        except (OSError, subprocess.SubprocessError) as e:
            print(f"vga-fmu check: {e}", file=sys.stderr)
            return EXIT_UNCHECKABLE
    suites, status, t_all = [], EXIT_PASS, time.perf_counter()
    uncheckable = False
    for path in args.fmus:
        t0 = time.perf_counter()
        try:
            contract, claimed, results, seconds = check_in_child(
                path, args.contract, args.quick, args.reference, check_timeout=check_timeout,
                fmu_timeout=fmu_timeout, sandbox=args.sandbox)
        except (NotCheckable, OSError, RuntimeError) as e:  # RuntimeError: no folder to extract into (SetupError)
            r = CheckResult("fmu", "error", message=str(e), seconds=time.perf_counter() - t0)
            print(f"== {path}")
            print(format_line(r))
            suites.append((str(path), [r], r.seconds))
            uncheckable = True
            continue
        print_fmu(path, contract, claimed, results, seconds, args.verbose)
        suites.append((f"{contract['modelName']} ({path})", results, seconds))
        status = max(status, exit_status(results))
    every = [r for s in suites for r in s[1]]
    seconds = time.perf_counter() - t_all
    if len(args.fmus) > 1:
        print(f"== all: {summary_line(every, seconds)}")
    if args.junit:
        try:
            write_junit(args.junit, suites, seconds)
        except OSError as e:
            print(f"vga-fmu check: --junit {args.junit}: not written ({e.strerror or e})", file=sys.stderr)
            return EXIT_UNCHECKABLE
        print(f"wrote {args.junit}")
    return EXIT_UNCHECKABLE if uncheckable else (EXIT_FAIL if status else EXIT_PASS)


def add_parser(sub) -> None:
    """Register ``vga-fmu check`` on the subparsers ``sub``."""
    p = sub.add_parser("check", help="check FMUs against their published contract (interface and behaviour)",
                       description="Check FMUs against their published contract, each in a process of its own "
                                   "under time limits. Exit 0: all passed; 1: a check failed, errored or timed "
                                   "out; 2: an FMU could not be checked at all. docs/contract.md")
    p.add_argument("fmus", nargs="+", metavar="FMU", help="FMU files (any FMI 2.0 or 3.0 co-simulation FMU)")
    p.add_argument("--contract", metavar="NAME", help="the contract to check against (default: the FMU's "
                                                      "modelName)")
    p.add_argument("--quick", action="store_true", help="interface checks only (nothing is run)")
    p.add_argument("--junit", metavar="FILE", help="write the results as JUnit XML")
    p.add_argument("--reference", metavar="DIR", help="also compare with the reference results in DIR "
                                                      "(<Model>_in.csv, _ref.csv, _ref.opt)")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="list every check (default: one line per FMU, and each failure and error in full)")
    p.add_argument("--timeout", type=float, default=CHECK_TIMEOUT, metavar="SECONDS",
                   help=f"time limit of each check (default {CHECK_TIMEOUT:g} s); on expiry the FMU's process "
                        "is killed and the check reported as an error")
    p.add_argument("--fmu-timeout", type=float, default=FMU_TIMEOUT, metavar="SECONDS",
                   help=f"time limit of all the checks of one FMU (default {FMU_TIMEOUT:g} s)")
    p.add_argument("--sandbox", action="store_true",
                   help="run each FMU's checks under bubblewrap (bwrap): the file system read-only but the "
                        "check's scratch folder, no network; for an FMU from a supplier")
    p.set_defaults(func=cmd_check)
