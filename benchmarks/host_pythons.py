#!/usr/bin/env python3
"""Which per-step code one built FMU runs under each host Python, and how its results compare.

    python benchmarks/host_pythons.py [--fmu fmus/VgaActuator.fmu] [--python 3.X=/path/to/python ...]

Runs the FMU in a fresh fmpy process on CPython 3.10, 3.11 and 3.13 (the host venvs of
tests/test_host_pythons.py: this interpreter, ``.venv-3.X`` or ``build/host-pythons/3.X``), each once as
it comes and once with ``VGA_FMU_PURE_PYTHON=1``: the Fig. 11 force reference with a 2 Hz alpha sine,
0.3 s at 1 ms. Prints, per host, the path the FMU logged and the largest difference of any output
(all 19, every step) to the 3.11 compiled run. Per-step costs: benchmarks/bench_actuator.py.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from test_host_pythons import FMU, VERSIONS, _host  # noqa: E402



def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default=str(ROOT / "fmus" / "VgaActuator.fmu"))
    args = ap.parse_args(argv)
    rows, ref = [], None
    for v in VERSIONS:
        py = _host(v)
        if py is None:
            print(f"Python {v}: not on this machine")
            continue
        for pure in (False, True):
            env = {k: x for k, x in os.environ.items() if k not in ("PYTHONPATH", "VGA_FMU_PURE_PYTHON")}
            if pure:
                env["VGA_FMU_PURE_PYTHON"] = "1"
            out = subprocess.run([py, "-c", FMU, args.fmu], capture_output=True, text=True, env=env, cwd="/tmp")
            if out.returncode != 0:
                print(f"Python {v}: failed: {out.stderr[-500:]}")
                continue
            got = json.loads(out.stdout.strip().splitlines()[-1])
            path = "compiled" if "compiled" in got["logs"][0] else "pure Python"
            vals = [[float(x) for x in r] for r in got["rows"]]
            if v == "3.11" and not pure:
                ref = vals
            rows.append((v, path, vals))
    print(f"{'host Python':12s} {'per-step code':14s}  max |difference| of any output to 3.11 compiled")
    for v, path, vals in rows:
        diff = max(abs(a - b) for ra, rb in zip(vals, ref) for a, b in zip(ra, rb)) if ref else float("nan")
        print(f"{v:12s} {path:14s}  {diff:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
