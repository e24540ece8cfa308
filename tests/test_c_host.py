"""VgaActuator in a C FMI 2.0 host (tests/c_host/host.c): what a C/C++ vehicle tool does.

The host is compiled with the system C compiler and run in a clean environment
with only what docs/vehicle-integration.md tells a user to set: LD_PRELOAD of
libpython, PYTHONHOME (where that libpython's standard library is) and
PYTHONPATH (packages of a virtual environment). Skipped, with the reason, only
when no C compiler or no shared libpython is found.
"""

import math
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from vga_fmu.actuator import Actuator
from vga_fmu.coupling import Coupled
from vga_fmu.parameters import Hold

HOST_C = Path(__file__).parent / "c_host" / "host.c"
F0, AMP, FREQ, H, N = 350 * 9.81, 200.0, 10.0, 1e-3, 60


def c_compiler():
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc):
            return shutil.which(cc)
    return None


def libpython():
    """The shared libpython of this interpreter, from sysconfig (LIBDIR/INSTSONAME or LDLIBRARY)."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    for key in ("INSTSONAME", "LDLIBRARY"):
        name = sysconfig.get_config_var(key) or ""
        if ".so" in name and (Path(libdir) / name).is_file():  # not a static libpython3.X.a
            return Path(libdir) / name
    return None


def test_libpython_lookup_finds_a_shared_library():
    p = libpython()
    if p is None:
        pytest.skip(f"no shared libpython in LIBDIR={sysconfig.get_config_var('LIBDIR')!r} "
                    f"(INSTSONAME={sysconfig.get_config_var('INSTSONAME')!r}, "
                    f"LDLIBRARY={sysconfig.get_config_var('LDLIBRARY')!r}): a static Python build")
    assert p.is_file() and ".so" in p.name


def test_c_host_steps_vga_actuator_like_the_library(fmu_paths, tmp_path):
    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler (cc, gcc, clang or $CC) on PATH")
    lib = libpython()
    if lib is None:
        pytest.skip("no shared libpython for this interpreter (sysconfig LIBDIR/INSTSONAME, LDLIBRARY)")
    if not sys.platform.startswith("linux"):
        pytest.skip("the C host test uses dlopen and the linux64 binary")

    exe = tmp_path / "host"
    build = subprocess.run([cc, "-O1", "-Wall", "-o", str(exe), str(HOST_C), "-ldl", "-lm"],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr

    fmu = fmu_paths["VgaActuator"]
    unzipped = tmp_path / "VgaActuator"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzipped)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    binary = unzipped / "binaries" / "linux64" / "VgaActuator.so"
    env = {"PATH": "/usr/bin:/bin", "LD_PRELOAD": str(lib), "PYTHONHOME": sys.base_prefix,
           "PYTHONPATH": sysconfig.get_paths()["purelib"]}
    run = subprocess.run(
        [str(exe), str(binary), md.guid, (unzipped / "resources").as_uri(), str(vr["F_ref"]),
         str(vr["alpha"]), str(vr["F_act"]), str(vr["E_elec"]), repr(H), str(N), repr(F0), repr(AMP),
         repr(FREQ), "0.02"],
        capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 0, run.stderr
    rows = [[float(v) for v in line.split()] for line in run.stdout.splitlines()]
    assert len(rows) == N

    act = Coupled(Actuator(hold=Hold()), 2)  # the same coupling, in-process, with the FMU's default hold
    for k, (t, F_act, E_elec) in enumerate(rows):
        assert t == pytest.approx(k * H)
        F_ref = F0 + AMP * math.sin(2 * math.pi * FREQ * k * H)
        assert F_act == pytest.approx(act.model.evaluate(F_ref, 0.02)["F_act"], rel=1e-9)
        assert E_elec == pytest.approx(act.model.E_elec, rel=1e-9, abs=1e-9)
        act.step((F_ref, 0.02), H)
    assert rows[-1][1] != pytest.approx(rows[0][1], abs=1.0)  # the force moved
