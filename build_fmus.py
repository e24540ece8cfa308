#!/usr/bin/env python3
"""Build the vga-fmu FMUs into fmus/ (FMI 2.0) or, with --fmi 3, fmus/fmi3/ (FMI 3.0) and validate them
(python build_fmus.py --help)."""

import sys
from pathlib import Path

try:
    from vga_fmu.cli.build import main
except ImportError:  # running from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parent / "src"))
    from vga_fmu.cli.build import main

if __name__ == "__main__":
    sys.exit(main())
