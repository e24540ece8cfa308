"""One FMU, compiled per-step code under every host Python: VgaActuator in fmpy on CPython 3.10, 3.11, 3.13.

The build compiles the per-step modules for each CPython 3.10-3.13 the machine has a Cython build venv for
(``python -m vga_fmu.fmi.cython_build --prepare``; .ci/run does it) and the FMU carries one extension file
per version; at import each host interpreter picks its own. Here one built FMU runs in a fresh fmpy
process on each version: each must log the compiled path for its own ABI, and all give the same outputs,
bit for bit. A host venv with fmpy is made per version under ``build/host-pythons/<3.X>`` when missing.
"""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
VERSIONS = ("3.10", "3.11", "3.13")

pytestmark = pytest.mark.e2e

FMU = """
import json, math, sys
import numpy as np
from fmpy import simulate_fmu
F0 = 350 * 9.81
t = np.arange(0, 0.3 + 5e-4, 1e-3)
sig = np.array([(x, F0 + 200 * math.sin(2 * math.pi * 10 * x), 0.1 * math.sin(2 * math.pi * 2 * x)) for x in t],
               dtype=[('time', float), ('F_ref', float), ('alpha', float)])
logs = []
r = simulate_fmu(sys.argv[1], stop_time=0.3, output_interval=1e-3, input=sig, debug_logging=True,
                 logger=lambda *a: logs.append(a[4].decode()))
outs = [n for n in r.dtype.names if n != 'time']
print(json.dumps({"version": "%d.%d" % sys.version_info[:2],
                  "rows": [[repr(float(r[n][k])) for n in outs] for k in range(len(r))],
                  "logs": [m for m in logs if 'per-step code' in m]}))
"""


def _host(version):
    """A Python of ``version`` with fmpy: this one, CI's ``.venv-3.X``, or a host venv made under build/."""
    if "%d.%d" % sys.version_info[:2] == version:
        return sys.executable
    for cand in (ROOT / f".venv-{version}" / "bin" / "python", ROOT / "build" / "host-pythons" / version / "bin" / "python"):
        if cand.is_file() and subprocess.run([str(cand), "-c", "import fmpy"], capture_output=True).returncode == 0:
            return str(cand)
    from vga_fmu.fmi.cython_build import base_interpreters

    base = base_interpreters().get(version)
    if base is None:
        return None
    venv = ROOT / "build" / "host-pythons" / version
    subprocess.run([base, "-m", "venv", str(venv)], check=True, capture_output=True, timeout=300)
    out = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q", "fmpy"], capture_output=True,
                         text=True, timeout=1500)
    assert out.returncode == 0, out.stderr[-2000:]
    return str(venv / "bin" / "python")


def test_one_fmu_runs_compiled_on_each_host_python_with_equal_results(fmu_paths, tmp_path):
    path = fmu_paths["VgaActuator"]
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
    results = {}
    for v in VERSIONS:
        abi = f"cpython-{v.replace('.', '')}-x86_64-linux-gnu.so"
        if f"resources/vga_fmu/actuator.{abi}" not in names:
            msg = (f"the FMU carries no compiled modules for Python {v} (no Cython build venv: "
                   "python -m vga_fmu.fmi.cython_build --prepare)")
            if os.environ.get("CI"):
                pytest.fail(msg)
            pytest.skip(msg)
        py = _host(v)
        if py is None:
            pytest.skip(f"no Python {v} on this machine")
        env = {k: val for k, val in os.environ.items() if k not in ("PYTHONPATH", "VGA_FMU_PURE_PYTHON")}
        out = subprocess.run([py, "-c", FMU, str(path)], capture_output=True, text=True, cwd=tmp_path, env=env,
                             timeout=600)
        assert out.returncode == 0, (v, out.stderr[-3000:])
        got = json.loads(out.stdout.strip().splitlines()[-1])
        assert got["version"] == v
        assert len(got["logs"]) == 1 and "per-step code: compiled (Cython" in got["logs"][0] \
            and abi in got["logs"][0], (v, got["logs"])
        results[v] = got["rows"]
    assert results["3.10"] == results["3.11"] == results["3.13"]
    assert len({row[0] for row in results["3.11"]}) > 100  # F_act really moves
