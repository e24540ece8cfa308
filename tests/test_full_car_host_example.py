"""The full car from a user's own host: docs/full-vehicle.md, section 13, run as a user runs it.

The example (fmpy's low-level FMU2Slave: FullCar, FullCarController, four VgaActuator in the
master's Gauss-Seidel order) is taken from the doc, run in a fresh interpreter in another folder
with only fmpy imported, and compared with the master's run of the same case (wiring full_car,
the same a_y ramp, Gauss-Seidel): every recorded value to 1e-9 relative to 1 + max |x|. The
line it prints is the one the doc states.
"""

import csv
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vga_fmu.cosim import run_scenario

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "full-vehicle.md"
MARK = "<!-- full-car host example"
RTOL = 1e-9
CORNERS = ("FL", "FR", "RL", "RR")


def example_code() -> str:
    text = DOC.read_text()
    after = text[text.index(MARK):]
    m = re.search(r"```python\n(.*?)```", after, flags=re.S)
    return m.group(1)


def stated_line() -> str:
    """The output line the doc says the example prints."""
    text = DOC.read_text()
    m = re.search(r"It prints\s*\n\s*```text\n(t = .*?)\n```", text[text.index(MARK):], flags=re.S)
    return m.group(1).strip()


def master_run(fmu_dir):
    ramp = {"ramp": {"start": 0.5, "stop": 1.5, "from": 0.0, "to": 4.905}}
    doc = {"wiring": "full_car", "inputs": {"car.a_y": ramp, "ctl.a_y": ramp},
           "simulation": {"stop_time": 2.0, "step": 1e-3},
           "record": {"variables": ["car.roll", "car.a_seat", "car.travel_FL", "ctl.F_ref_FL", "vga_FL.F_act",
                                    "vga_FR.F_act"] + [f"vga_{c}.E_elec" for c in CORNERS]}}
    res = run_scenario(doc, fmu_dir=fmu_dir)
    ref = {k: np.asarray(res[k]) for k in ("time", "car.roll", "car.a_seat", "car.travel_FL", "ctl.F_ref_FL",
                                            "vga_FL.F_act", "vga_FR.F_act")}
    ref["E_elec_sum"] = sum(np.asarray(res[f"vga_{c}.E_elec"]) for c in CORNERS)
    return ref


@pytest.mark.e2e  # 6 s
def test_the_docs_full_car_host_example_reproduces_the_master(fmu_paths, tmp_path):
    fmu_dir = Path(fmu_paths["FullCar"]).parent
    (tmp_path / "example.py").write_text(example_code())
    runner = ("import runpy, sys\n"
              "sys.argv = ['example.py', sys.argv[1]]\n"
              "runpy.run_path('example.py', run_name='__main__')\n"
              "assert 'vga_fmu' not in sys.modules and 'vga_fmu.cosim' not in sys.modules\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([sys.executable, "-c", runner, str(fmu_dir)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, (out.stdout + out.stderr)[-3000:]
    with open(tmp_path / "full_car_host.csv") as f:
        r = csv.reader(f)
        header = next(r)
        data = np.array([[float(x) for x in row] for row in r])
    got = dict(zip(header, data.T))
    ref = master_run(fmu_dir)
    np.testing.assert_allclose(got["time"], ref["time"], rtol=0, atol=1e-12)
    for k in header[1:]:
        d = float(np.max(np.abs(got[k] - ref[k])) / (1.0 + np.max(np.abs(ref[k]))))
        assert d < RTOL, (k, d)
    assert np.max(np.abs(got["car.roll"])) > 1e-3  # the car really rolled and the VGAs held it
    assert np.ptp(got["vga_FL.F_act"]) > 100.0
    assert out.stdout.strip().splitlines()[-1] == stated_line()
