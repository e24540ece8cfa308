"""``python -m vga_fmu.cli``: the ``vga-fmu`` command line."""

import sys

from . import console

sys.exit(console())
