"""Run the command line in this process: ``vga_fmu.cli.main(argv)`` in a folder, with environment
variables set, stdout and stderr captured; for the campaign cases where a crash or a hang of the
interpreter is not the point (those keep a fresh interpreter with limits)."""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import traceback
from pathlib import Path


def run_cli(argv: list[str], folder: Path, env: dict | None = None) -> tuple[int, str]:
    """(exit status, stderr) of ``vga_fmu.cli.main(argv)`` run in ``folder`` with ``env``.

    An exception escaping ``main`` is printed to the captured stderr as its traceback and gives
    status -1 (a crash, as a killed process's negative status). One call at a time: it changes this
    process's working folder and environment, and restores both.
    """
    from vga_fmu.cli import main

    env = dict(env or {})
    cwd, saved = os.getcwd(), {k: os.environ.get(k) for k in env}
    err, out = io.StringIO(), io.StringIO()
    os.chdir(folder)
    os.environ.update(env)
    tempfile.tempdir = None  # TMPDIR is read again
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                rc = main([str(a) for a in argv])
            except SystemExit as e:  # argparse's usage errors
                rc = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            except BaseException:  # noqa: BLE001 - a crash is what a campaign counts
                traceback.print_exc(file=err)
                rc = -1
    finally:
        os.chdir(cwd)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        tempfile.tempdir = None
    return rc, err.getvalue()
