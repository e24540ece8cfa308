"""FMUs that returned fmi2Fatal (or fmi3Fatal) in this process, and how such a process ends.

After a fatal status the FMI standard allows no further call to the FMU; the master and the check
host make none (not even fmi2FreeInstance). A Python FMU built with pythonfmu 0.7 has by then already
released Python objects it still refers to (tools/upstream/pythonfmu_fatal): the heap of the
process is damaged, and the interpreter's finalization at exit may abort it (``corrupted
double-linked list``, SIGABRT) after everything was reported. :func:`end_process` ends such a
process with its exit status without that finalization, once every stream is flushed; the
``vga-fmu`` command line calls it on its way out, and a program that runs FMUs through
:mod:`vga_fmu.cosim` or :mod:`vga_fmu.contract.host` can do the same. Standard library only.
"""

from __future__ import annotations

import os
import sys

#: what returned a fatal status in this process, one line each (the FMU, the call, the time)
SEEN: list = []


def note(what: str) -> None:
    """Record that an FMU returned a fatal status (``what``: the FMU, the call and the time)."""
    SEEN.append(what)


def end_process(status: int) -> int:
    """``status`` if no FMU returned a fatal status in this process; otherwise flush stdout and stderr
    and end the process now with ``status`` (``os._exit``: no finalization of a damaged heap)."""
    if not SEEN:
        return status
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more to write
            pass
    os._exit(int(status) & 0xFF)
