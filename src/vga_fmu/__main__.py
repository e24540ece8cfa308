"""``python -m vga_fmu``: the ``vga-fmu`` command line, for an environment without its console script."""

import sys

from .cli import console

sys.exit(console(prog="python -m vga_fmu"))
