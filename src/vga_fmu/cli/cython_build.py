"""``python -m vga_fmu.fmi.cython_build``: compile the per-step modules (:mod:`vga_fmu.fmi.cython_build`)."""

from __future__ import annotations

import argparse

from ..fmi import cython_build


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Compile the per-step modules (for every CPython of the machine)")
    ap.add_argument("--prepare", action="store_true",
                    help="first make a build venv with Cython for each other CPython 3.10-3.13 found")
    args = ap.parse_args(argv)
    if args.prepare:
        cython_build.prepare()
    files, note = cython_build.compiled_files()
    print(note)
    return 0 if files else 1
