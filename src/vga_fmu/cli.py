"""The ``vga-fmu`` command line (``vga-fmu --help``)."""

from __future__ import annotations

import argparse
import sys


def _cmd_build(args) -> int:
    from .fmi.buildcli import main as build_main

    if args.standalone:
        from .fmi.standalone import main as standalone_main

        return standalone_main(list(args.names) + (["--out", args.out] if args.out else []) + ["--fmi", args.fmi]
                               + (["--force"] if args.force else []) + (["--verbose"] if args.verbose else []))

    argv = (list(args.names) + (["--out", args.out] if args.out else []) + ["--fmi", args.fmi]
            + (["--force"] if args.force else []) + (["--quiet"] if args.quiet else [])
            + (["--verbose"] if args.verbose else []))
    return build_main(argv)


def make_parser(prog: str = "vga-fmu") -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=prog, description="Variable geometry actuator FMUs "
                                                        "(also run as python -m vga_fmu)")
    from . import __version__

    ap.add_argument("--version", action="version", version=f"vga-fmu {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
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
    b.set_defaults(func=_cmd_build)
    from .cosim.cli import add_parser as add_cosim  # run, validate, info

    add_cosim(sub)
    from .analysis.paper import add_parser as add_paper
    from .sweep import add_parser as add_sweep

    add_sweep(sub)
    add_paper(sub)
    from .ssp import add_parser as add_ssp  # export-ssp

    add_ssp(sub)
    from .hostenv import add_parser as add_host_env  # host-env

    add_host_env(sub)
    from .contract.cli import add_parser as add_check  # check

    add_check(sub)
    from .cosim.suite import add_parser as add_test  # test: scenarios with expect: sections

    add_test(sub)
    from .reference import add_parser as add_reference  # reference, compare: cross-check files

    add_reference(sub)
    from .report import add_parser as add_report  # report

    add_report(sub)
    return ap


def main(argv=None, prog: str = "vga-fmu") -> int:
    from .files import InputFileError, OutputFileError

    args = make_parser(prog).parse_args(argv)
    try:
        status = args.func(args)
        sys.stdout.flush()  # here, not at exit, so that a closed pipe is handled below
        return status
    except (InputFileError, OutputFileError) as e:  # a device, FIFO or folder named as a file; a full disk
        print(f"vga-fmu {args.command}: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (`vga-fmu validate X | head -1`): stop quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 141  # 128 + SIGPIPE, as a shell reports a command stopped by a closed pipe
    except OSError as e:  # a full disk under a writer that does not name it (not a closed pipe: above)
        import errno

        if e.errno not in (errno.ENOSPC, errno.EDQUOT):
            raise
        print(f"vga-fmu {args.command}: {e.filename or 'a file'}: cannot write: no space left on the device "
              f"(disk full or quota reached)", file=sys.stderr)
        return 2


def console(argv=None, prog: str = "vga-fmu") -> int:
    """The console script: :func:`main`, then the process ends as :func:`vga_fmu.fatal.end_process`
    says (at once, without finalization, if an FMU returned a fatal status in it)."""
    from .fatal import end_process

    return end_process(main(argv, prog))


if __name__ == "__main__":
    sys.exit(console())
