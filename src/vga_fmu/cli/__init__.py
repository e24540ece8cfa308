"""The command line: ``vga-fmu`` (``vga-fmu --help``) and the developer entries ``python -m vga_fmu.X``.

The top layer of the package (vga_fmu._layers). One module per command or family of commands, each
holding its argparse and turning the parsed arguments into calls of the library's plain functions:
:mod:`.build` (``build``), :mod:`.cosim` (``run``, ``validate``, ``info``), :mod:`.test`,
:mod:`.check`, :mod:`.sweep`, :mod:`.paper`, :mod:`.ssp` (``export-ssp``), :mod:`.hostenv`
(``host-env``), :mod:`.reference` (``reference``, ``compare``), :mod:`.report`; the developer entries
:mod:`.contract`, :mod:`.docgen`, :mod:`.catalogue`, :mod:`.cython_build`, :mod:`.ride_design`,
:mod:`.fullcar`. No module below this layer imports argparse or defines an ``add_parser``
(vga_fmu._layers, tests/test_layers.py).
"""

from __future__ import annotations

import argparse
import sys


def make_parser(prog: str = "vga-fmu") -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=prog, description="Variable geometry actuator FMUs "
                                                        "(also run as python -m vga_fmu)")
    from .. import __version__

    ap.add_argument("--version", action="version", version=f"vga-fmu {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    from . import build, check, cosim, hostenv, paper, reference, report, ssp, sweep, test

    build.add_parser(sub)
    cosim.add_parser(sub)  # run, validate, info
    sweep.add_parser(sub)
    paper.add_parser(sub)
    ssp.add_parser(sub)  # export-ssp
    hostenv.add_parser(sub)  # host-env
    check.add_parser(sub)
    test.add_parser(sub)  # test: scenarios with expect: sections
    reference.add_parser(sub)  # reference, compare: cross-check files
    report.add_parser(sub)
    return ap


def main(argv=None, prog: str = "vga-fmu") -> int:
    from ..files import InputFileError, OutputFileError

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
    from ..fatal import end_process

    return end_process(main(argv, prog))
