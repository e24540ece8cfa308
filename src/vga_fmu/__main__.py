"""``python -m vga_fmu``: the ``vga-fmu`` command line, for an environment without its console script."""

import sys

from .cli import main

sys.exit(main(prog="python -m vga_fmu"))
