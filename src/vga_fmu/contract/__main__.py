"""``python -m vga_fmu.contract``: regenerate the published FMU contracts (:mod:`vga_fmu.cli.contract`)."""

import sys

from ..cli.contract import main

sys.exit(main())
