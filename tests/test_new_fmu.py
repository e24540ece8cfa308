"""A new FMU, added as CONTRIBUTING.md ("Adding an FMU") says, in a copy of the package: its physics
and its slave (whose docstring is its doc paragraph) are new files, nothing of the package is edited,
and it brings a new parameter, new signals and a new unit, declared beside their use. Discovery lists
it, the contract generator, docs/fmus.md and the docs' generated tables take it, and it builds into an
FMU that fmpy validates with no problem and simulates in a fresh process elsewhere. A name declared
twice with another meaning is refused, naming both places.

The test module gives itself its tier (``pytestmark``), as a new FMU's test does: tests/conftest.py
needs no row for it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from vga_fmu.fmi.models import FMU_MODULES
from vga_fmu.fmi.units import BASE_UNITS, INPUT_RANGES, SIGNALS, declare_signal, declare_unit
from vga_fmu.parameters import NONNEGATIVE, PARAMETERS, RANGES, declare_parameter

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parent.parent

#: the new FMU's physics: src/vga_fmu/vehicle/demo_damper.py (the vehicle layer takes it)
PHYSICS = '''\
"""A linear viscous damper and its impulse, for the test of a new FMU.

(D1) F_demo = -c_demo v_demo; (D2) p_demo = the integral of F_demo over time, exact for a held v_demo.
"""

from ..parameters import NONNEGATIVE, check, declare_parameter

declare_parameter("c_demo", 1500.0, "N.s/m", "Damping coefficient of the demo damper",
                  "designed: a car damper's order of magnitude", (0.0, 1e6, "no damping to 100 times a car "
                  "damper's (about 1e4 N.s/m)"), NONNEGATIVE)


def F_demo(c_demo: float, v_demo: float) -> float:
    """Damper force, (D1) [N]."""
    return -c_demo * v_demo


class DemoDamper:
    """The damper's state: the impulse p_demo (D2)."""

    def __init__(self, c_demo: float):
        self.c_demo = check("c_demo", c_demo)
        self.p_demo = 0.0

    def advance(self, v_demo: float, h: float) -> None:
        self.p_demo += F_demo(self.c_demo, v_demo) * h  # (D2), exact for v_demo held over h

    def get_state(self) -> list[float]:
        return [self.p_demo]

    def set_state(self, s) -> None:
        (self.p_demo,) = (float(x) for x in s)
'''

DOC_PARAGRAPH = ("Demo damper: a linear viscous damper, force minus c_demo times the relative velocity (D1), "
                 "and the impulse of that force since the start (D2). Its paragraph in docs/fmus.md is this "
                 "docstring, written once beside the interface it describes.")

#: the new FMU's slave: src/vga_fmu/fmi/models/demo_damper_fmu.py
SLAVE = f'''\
"""FMU script: DemoDamper (a linear viscous damper, (D1)-(D2) of :mod:`vga_fmu.vehicle.demo_damper`)."""

from ..slave import VgaSlave
from ..units import declare_signal, declare_unit
from ...vehicle.demo_damper import F_demo, DemoDamper as DamperState

declare_unit("N.s", (1, 1, -1, 0, 0))
declare_signal("v_demo", "m/s", "Relative velocity across the demo damper, extension positive",
               (-20.0, 20.0, "twice the 10 m/s a suspension reaches over a pothole"))
declare_signal("F_demo", "N", "Force of the demo damper, (D1)")
declare_signal("p_demo", "N.s", "Impulse of the demo damper's force since the start, (D2)")


class DemoDamper(VgaSlave):
    """{DOC_PARAGRAPH}"""

    INPUTS = (("v_demo", 0.0, None),)
    OUTPUTS = (("F_demo", ("v_demo",)), ("p_demo", ()))
    PARAMETERS = ("c_demo",)
    DEFAULT_STEP = 1e-3

    def make_model(self):
        return DamperState(self.c_demo)

    def compute_outputs(self):
        self.F_demo = F_demo(self.model.c_demo, self.v_demo)
        self.p_demo = self.model.p_demo

    def advance(self, h):
        self.model.advance(self.v_demo, h)
'''

#: in the copy, after the FMU is added: what discovery, the tables, the contract generator give
INSPECT = '''\
import json
import vga_fmu
from vga_fmu.fmi.models import FMU_MODULES, slave_class
from vga_fmu.fmi.units import BASE_UNITS, INPUT_RANGES, SIGNALS
from vga_fmu.parameters import PARAMETERS, RANGES, check
from vga_fmu import contract
try:
    check("c_demo", 2e6)
    refused = None
except ValueError as e:
    refused = str(e)
print(json.dumps({"package": vga_fmu.__file__, "fmus": FMU_MODULES, "signal": SIGNALS["v_demo"],
                  "input_range": INPUT_RANGES["v_demo"], "unit": BASE_UNITS["N.s"], "p_unit": SIGNALS["p_demo"],
                  "parameter": [PARAMETERS["c_demo"].unit, PARAMETERS["c_demo"].value], "range": RANGES["c_demo"],
                  "refused": refused, "contract": contract.generate("DemoDamper"),
                  "interface": slave_class("DemoDamper").interface()}))
'''

#: a third party: another folder, a fresh process, only fmpy
HOST = '''\
import json, sys
import numpy as np
import fmpy
from fmpy.validation import validate_fmu
path = sys.argv[1]
problems = validate_fmu(path)
u = np.array([(0.0, 0.5), (1.0, 0.5)], dtype=[("time", np.float64), ("v_demo", np.float64)])
r = fmpy.simulate_fmu(path, stop_time=1.0, output_interval=1e-3, input=u, start_values={"c_demo": 2000.0},
                      output=["F_demo", "p_demo"])
md = fmpy.read_model_description(path)
print(json.dumps({"problems": [str(p) for p in problems], "t": float(r["time"][-1]),
                  "F": float(r["F_demo"][-1]), "p": float(r["p_demo"][-1]),
                  "units": {v.name: v.unit for v in md.modelVariables}, "vga_fmu": "vga_fmu" in sys.modules}))
'''


def _run(args, cwd, env, ok=True):
    p = subprocess.run(args, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       timeout=600)
    if ok:
        assert p.returncode == 0, f"{args}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A copy of the source checkout (the package and docs/), with the new FMU's two files added."""
    root = tmp_path_factory.mktemp("checkout")
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.pyd", "*.c", "*.html", "_compiled.json")
    shutil.copytree(ROOT / "src" / "vga_fmu", root / "src" / "vga_fmu", ignore=ignore)
    shutil.copytree(ROOT / "docs", root / "docs")
    pkg = root / "src" / "vga_fmu"
    for rel in ("vehicle/demo_damper.py", "fmi/models/demo_damper_fmu.py"):
        assert not (pkg / rel).exists()
    before = {p.relative_to(root): p.read_bytes() for p in root.rglob("*") if p.is_file()}
    (pkg / "vehicle" / "demo_damper.py").write_text(PHYSICS)
    (pkg / "fmi" / "models" / "demo_damper_fmu.py").write_text(SLAVE)
    env = dict(os.environ, PYTHONPATH=str(root / "src"), VGA_FMU_PURE_PYTHON="1")
    return root, env, before


def test_a_new_fmu_is_found_documented_contracted_built_and_runs(checkout, tmp_path):
    root, env, before = checkout
    py = sys.executable
    # nothing of the package was edited: only the two new files are new
    after = {p.relative_to(root): p.read_bytes() for p in root.rglob("*") if p.is_file()}
    assert {k: v for k, v in after.items() if k in before} == before
    assert sorted(map(str, set(after) - set(before))) == ["src/vga_fmu/fmi/models/demo_damper_fmu.py",
                                                          "src/vga_fmu/vehicle/demo_damper.py"]
    # discovery, the tables, the contract generator
    got = json.loads(_run([py, "-c", INSPECT], root, env).stdout)
    assert got["package"] == str(root / "src" / "vga_fmu" / "__init__.py")
    assert list(got["fmus"]) == list(FMU_MODULES) + ["DemoDamper"]  # the twelve first, in their order
    assert got["fmus"]["DemoDamper"] == "demo_damper_fmu"
    assert got["signal"] == ["m/s", "Relative velocity across the demo damper, extension positive"]
    assert got["input_range"][:2] == [-20.0, 20.0] and got["unit"] == [1, 1, -1, 0, 0]
    assert got["p_unit"][0] == "N.s" and got["parameter"] == ["N.s/m", 1500.0]
    assert got["range"][:2] == [0.0, 1e6]
    assert got["refused"].startswith("parameter c_demo = 2e+06 N.s/m: outside its physical range")
    c = got["contract"]
    assert c["modelName"] == "DemoDamper" and c["description"] == DOC_PARAGRAPH.split("\n")[0]
    assert [(v["name"], v["causality"], v["unit"], v["min"], v["max"]) for v in c["variables"]] == [
        ("v_demo", "input", "m/s", -20.0, 20.0), ("c_demo", "parameter", "N.s/m", 0.0, 1e6),
        ("F_demo", "output", "N", None, None), ("p_demo", "output", "N.s", None, None)]
    assert "input_range" in c["behaviour"]
    # the published contract: generated, then up to date
    assert _run([py, "-m", "vga_fmu.contract"], root, env, ok=False).returncode == 1  # none yet
    _run([py, "-m", "vga_fmu.contract", "--write", "DemoDamper"], root, env)
    assert json.loads((root / "src/vga_fmu/contract/data/DemoDamper.json").read_text())["version"] == "1.0"
    _run([py, "-m", "vga_fmu.contract"], root, env)
    # the docs: stale until regenerated, then the new FMU's section, paragraph and table rows are there
    assert _run([py, "-m", "vga_fmu.docgen", "--check"], root, env, ok=False).returncode == 1
    _run([py, "-m", "vga_fmu.docgen", "--write"], root, env)
    _run([py, "-m", "vga_fmu.docgen", "--check"], root, env)
    fmus_md = (root / "docs" / "fmus.md").read_text()
    assert fmus_md.rstrip().split("\n## ")[-1].startswith("DemoDamper\n\n" + DOC_PARAGRAPH + "\n")
    assert "| `p_demo` | `N.s` | - | Impulse of the demo damper's force since the start, (D2) |" in fmus_md
    model_md = (root / "docs" / "model.md").read_text()
    assert "| `c_demo` | DemoDamper | [0, 1e+06] N.s/m | no damping to 100 times" in model_md
    assert "| `v_demo` | DemoDamper | [-20, 20] m/s | twice the 10 m/s" in model_md
    assert "| `DemoDamper` | `v_demo` | `F_demo`, `p_demo` | - |" in (root / "docs" / "contract.md").read_text()
    head, _, _ = fmus_md.partition("\n## DemoDamper\n")  # the twelve's catalogue is as it was, around it
    kept = [ln for ln in head.rstrip("\n").split("\n") if not ln.startswith("| [`DemoDamper`]")]
    assert "\n".join(kept) + "\n" == (ROOT / "docs" / "fmus.md").read_text()
    # the build, and a third party's run of the FMU
    out = root / "fmus"
    _run([py, "-m", "vga_fmu", "build", "DemoDamper", "-o", str(out)], root, env)
    host = tmp_path / "host"
    host.mkdir()
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VGA_FMU_PURE_PYTHON")}
    r = json.loads(_run([py, "-c", HOST, str(out / "DemoDamper.fmu")], host, clean).stdout)
    assert r["problems"] == [] and not r["vga_fmu"]
    assert r["units"] == {"v_demo": "m/s", "c_demo": "N.s/m", "F_demo": "N", "p_demo": "N.s"}
    assert r["t"] == pytest.approx(1.0) and r["F"] == pytest.approx(-1000.0, rel=1e-12)
    assert r["p"] == pytest.approx(-1000.0, rel=1e-9)  # -c v t, (D2)


def test_a_name_declared_again_with_another_meaning_is_refused(checkout):
    root, env, _ = checkout
    clash = root / "src" / "vga_fmu" / "fmi" / "models" / "demo_clash_fmu.py"
    clash.write_text(textwrap.dedent('''\
        """FMU script: DemoClash (takes v_demo with another unit)."""
        from ..units import declare_signal
        from .demo_damper_fmu import DemoDamper

        declare_signal("v_demo", "m", "Relative velocity across the demo damper, extension positive",
                       (-20.0, 20.0, "twice the 10 m/s a suspension reaches over a pothole"))


        class DemoClash(DemoDamper):
            """Demo clash."""
        '''))
    try:
        p = _run([sys.executable, "-c", "from vga_fmu.fmi.models import FMU_MODULES; print(FMU_MODULES)"], root,
                 env, ok=False)
    finally:
        clash.unlink()
    assert p.returncode == 1
    assert ("ValueError: signal 'v_demo' declared in vga_fmu.fmi.models.demo_clash_fmu clashes with the one of "
            "vga_fmu.fmi.models.demo_damper_fmu: unit 'm' (here) vs 'm/s'") in p.stderr, p.stderr
    # a slave that uses a name nobody declared is refused, naming what to declare
    bare = clash.with_name("demo_bare_fmu.py")
    bare.write_text(SLAVE.replace("class DemoDamper(", "class DemoBare(").replace('declare_signal("p_demo"', '("p_demo"')
                    .replace("(\"c_demo\",)", "(\"c_demo\", \"k_bare\")"))
    try:
        p = _run([sys.executable, "-c", "from vga_fmu.fmi.models import FMU_MODULES"], root, env, ok=False)
    finally:
        bare.unlink()
    assert p.returncode == 1
    assert (f"ImportError: {bare}: DemoBare uses names no table holds: signal 'p_demo' (declare_signal); "
            "parameter 'k_bare' (declare_parameter)") in p.stderr, p.stderr
    # an FMU script without its slave class is refused, naming the file
    empty = clash.with_name("demo_empty_fmu.py")
    empty.write_text('"""FMU script: none (its class is missing)."""\nfrom .demo_damper_fmu import DemoDamper\n')
    try:
        p = _run([sys.executable, "-c", "from vga_fmu.fmi.models import FMU_MODULES"], root, env, ok=False)
    finally:
        empty.unlink()
    assert p.returncode == 1
    assert f"ImportError: {empty}: an FMU script defines exactly one VgaSlave subclass (named after the FMU), " \
           "not 0: none" in p.stderr, p.stderr


def test_declarations_in_process():
    """The same declaration again changes nothing; another unit, description, value or range, an
    unknown unit or a range without a reason is refused before anything is added."""
    sizes = len(PARAMETERS), len(RANGES), len(SIGNALS), len(INPUT_RANGES), len(BASE_UNITS)
    c_a = PARAMETERS["c_a"]
    assert declare_parameter("c_a", c_a.value, c_a.unit, c_a.description, c_a.source, c_a.limits, c_a.rule) is c_a
    declare_signal("U", *SIGNALS["U"], INPUT_RANGES["U"])
    declare_unit("N", BASE_UNITS["N"])
    with pytest.raises(ValueError, match=r"parameter 'c_a' declared in test_new_fmu clashes with the one of "
                                         r"vga_fmu.parameters: unit 'N/mm' \(here\) vs 'N/m'"):
        declare_parameter("c_a", c_a.value, "N/mm", c_a.description, c_a.source, c_a.limits, c_a.rule)
    with pytest.raises(ValueError, match=r"parameter 'c_a' .* clashes .*: value 1.0 \(here\) vs 15800.0"):
        declare_parameter("c_a", 1.0, c_a.unit, c_a.description, c_a.source, (0.5, 2.0, "x"), c_a.rule)
    with pytest.raises(ValueError, match=r"signal 'U' declared in test_new_fmu clashes .*: description 'volts'"):
        declare_signal("U", "V", "volts", INPUT_RANGES["U"])
    with pytest.raises(ValueError, match=r"signal 'x_new' .*: unit 'furlong' has no SI base exponents"):
        declare_signal("x_new", "furlong", "A length")
    with pytest.raises(ValueError, match=r"unit 'N' declared in test_new_fmu with exponents \(1, 1, -1, 0, 0\) "
                                         r"clashes"):
        declare_unit("N", (1, 1, -1, 0, 0))
    with pytest.raises(ValueError, match=r"parameter 'k_new' .*: its range needs a reason"):
        declare_parameter("k_new", 1.0, "N/m", "A stiffness", "a test", (0.0, 2.0, ""), NONNEGATIVE)
    with pytest.raises(ValueError, match=r"parameter 'k_new' .*: its range \[2, 3\] must .* hold its value 1"):
        declare_parameter("k_new", 1.0, "N/m", "A stiffness", "a test", (2.0, 3.0, "why"))
    with pytest.raises(ValueError, match=r"parameter 'k_new' .*: must be positive"):
        declare_parameter("k_new", 0.0, "N/m", "A stiffness", "a test", (0.0, 3.0, "why"))
    with pytest.raises(ValueError, match=r"signal 'y_new' .*: its input range \[1, 1\] must be finite"):
        declare_signal("y_new", "m", "A length", (1.0, 1.0, "why"))
    assert (len(PARAMETERS), len(RANGES), len(SIGNALS), len(INPUT_RANGES), len(BASE_UNITS)) == sizes
    assert "k_new" not in PARAMETERS and "x_new" not in SIGNALS
