"""pythonfmu 0.7 FMUs crash their host when extracted under a folder with a non-ASCII character or a '%'.

A minimal reproducer without any vga-fmu code: it builds a trivial pythonfmu slave (one output, no
inputs) with ``pythonfmu build`` and runs it with ``fmpy.simulate_fmu`` in a fresh process per
temporary folder (``TMPDIR`` set to a folder whose name is plain, has a space, an accented letter, a
literal ``%20`` or a ``+``). fmpy extracts the FMU under TMPDIR and passes
``Path(unzipdir, "resources").as_uri()`` to ``fmi2Instantiate``, percent-encoded as RFC 3986 asks
(``é`` -> ``%C3%A9``, ``%`` -> ``%25``, ``+`` -> ``%2B``). pythonfmu 0.7's ``fmi2Instantiate``
(src/pythonfmu/fmi2.cpp) decodes only ``%20``, so the FMU looks for its resources in a folder that
does not exist; ``findClass`` (src/pythonfmu/PySlaveInstance.cpp) then returns a null class without a
Python error set, ``handle_py_exception`` does nothing without one, and ``initialize`` calls
``PyObject_Call`` on the null pointer: SIGSEGV (exit -11 here, 139 from a shell).

Run: ``python tools/upstream/tmpdir_uri/repro.py`` (needs pythonfmu and fmpy; takes a few seconds).
Prints one line per folder: the name and the exit status of the simulating process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

SLAVE = textwrap.dedent('''
    from pythonfmu import Fmi2Causality, Fmi2Slave, Real


    class Trivial(Fmi2Slave):
        """A trivial slave: y = 1."""

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.y = 1.0
            self.register_variable(Real("y", causality=Fmi2Causality.output))

        def do_step(self, current_time, step_size):
            return True
''')

RUN = "import fmpy, sys; r = fmpy.simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=0.001); print(r['y'][-1])"

NAMES = ("tmp_plain", "tmp with space", "tmp_\u00e9", "tmp_%20x", "tmp_+x")


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="pythonfmu-uri-") as root:
        root = Path(root)
        (root / "trivial.py").write_text(SLAVE)
        subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(root / "trivial.py"), "-d", str(root)],
                       check=True, capture_output=True)
        fmu = root / "Trivial.fmu"
        for name in NAMES:
            tmp = root / name
            tmp.mkdir()
            p = subprocess.run([sys.executable, "-c", RUN, str(fmu)], env=dict(os.environ, TMPDIR=str(tmp)),
                               capture_output=True, text=True)
            print(f"TMPDIR=.../{name:16s} exit {p.returncode:4d}  {'ok' if p.returncode == 0 else 'CRASH'}")


if __name__ == "__main__":
    main()
