"""``vga-fmu check`` on FMUs that hang, crash, start processes or reach outside, and its outputs.

Each FMU is checked in a child process under a per-check and a per-FMU time limit; the child's
process group is killed when one runs out and the check is an error "timed out after N s" in the
printed lines and the JUnit; a child that dies names the check that was running; the scratch
folder goes on every exit path; ``--sandbox`` (bubblewrap) keeps the FMU from writing outside its
folder or reaching the network. The printed report: one line per FMU and each failure and error in
full (``-v``: every check), status names, one time in both places; the JUnit: characters XML 1.0
forbids escaped, never written over a folder or a device node.
"""

from __future__ import annotations

import os
import shutil
import socket
import stat
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from mutants import mutate

from vga_fmu.checks import CheckResult, junit_xml, xml_text

SLEEPS = """
import time as _time
_orig_do_step = VgaActuator.do_step
def _sleepy(self, current_time, step_size):
    if current_time >= 0.05:
        _time.sleep(1000)
    return _orig_do_step(self, current_time, step_size)
VgaActuator.do_step = _sleepy
"""

# a process started at import that keeps the FMU's output open (and records its pid)
BACKGROUND = """
import os as _os, subprocess as _sp
if _os.environ.get("VGA_FMU_TEST_PIDFILE"):
    _sp.Popen(["sh", "-c", 'echo $$ >> "$VGA_FMU_TEST_PIDFILE"; exec sleep 1000'])
"""

# the process dies (as a foreign FMU's does at its next instantiation after a failed doStep)
CRASH_AT_THIRD_INSTANCE = """
import os as _os, signal as _signal, sys as _sys
_orig_init = VgaActuator.__init__
def _init(self, **kw):
    _sys._vga_mutant_instances = getattr(_sys, "_vga_mutant_instances", 0) + 1
    if _sys._vga_mutant_instances == 3:
        _os.kill(_os.getpid(), _signal.SIGSEGV)
    _orig_init(self, **kw)
VgaActuator.__init__ = _init
"""

RAISES_IN_DO_STEP = """
_orig_do_step = VgaActuator.do_step
def _raises(self, current_time, step_size):
    if current_time >= 0.05:
        raise RuntimeError("a foreign FMU's bug")
    return _orig_do_step(self, current_time, step_size)
VgaActuator.do_step = _raises
"""

# at instantiation: a file outside the FMU's folder, and a connection to a port on this machine
REACHES_OUT = """
import os as _os, socket as _socket
_orig_init_w = VgaActuator.__init__
def _init_w(self, **kw):
    target = _os.environ.get("VGA_FMU_TEST_OUTSIDE")
    if target:
        try:
            with open(target, "a") as f:
                f.write("written by the FMU\\n")
        except OSError:
            pass
    port = _os.environ.get("VGA_FMU_TEST_PORT")
    if port:
        try:
            _socket.create_connection(("127.0.0.1", int(port)), timeout=1).close()
        except OSError:
            pass
    _orig_init_w(self, **kw)
VgaActuator.__init__ = _init_w
"""


def check(args, cwd, env=None, timeout=600):
    """``vga-fmu check ARGS`` in a fresh process: (exit status, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", *map(str, args)], cwd=cwd,
                       capture_output=True, text=True, errors="replace", timeout=timeout,
                       env=dict(os.environ, **(env or {})))
    return p.returncode, p.stdout, p.stderr


def junit_errors(path) -> dict:
    """{(suite, case): error message} of a JUnit file."""
    out = {}
    for suite in ET.parse(path).getroot():
        for case in suite:
            el = case.find("error")
            if el is not None:
                out[(suite.get("name"), case.get("name"))] = el.get("message")
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is not alive
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


# --- time limits, crashes, processes left behind, scratch folders -------------------------------------

@pytest.mark.campaign
def test_a_hanging_check_times_out_and_the_next_fmu_is_checked(fmu_paths, tmp_path):
    sleepy = mutate(fmu_paths["VgaActuator"], tmp_path / "sleepy.fmu", append=SLEEPS)
    junit = tmp_path / "j.xml"
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    rc, out, err = check([sleepy, fmu_paths["Skyhook"], "--timeout", "5", "--junit", junit], tmp_path,
                         env={"TMPDIR": str(scratch)}, timeout=300)
    assert rc == 1, out + err
    timed = [line for line in out.splitlines() if line.startswith("ERROR") and "timed out after 5 s" in line]
    assert len(timed) == 1 and timed[0].split()[1].startswith("behaviour."), out
    assert "Skyhook 1.0: " in out and out.split("== ")[-2].count("0 failed, 0 errors") == 1, out
    errors = junit_errors(junit)
    assert any("timed out after 5 s" in m for (s, _c), m in errors.items() if "sleepy" in s), errors
    assert list(scratch.iterdir()) == []  # the killed child's extraction is gone too


@pytest.mark.campaign
def test_the_per_fmu_time_limit(fmu_paths, tmp_path):
    sleepy = mutate(fmu_paths["VgaActuator"], tmp_path / "sleepy.fmu", append=SLEEPS)
    rc, out, err = check([sleepy, "--timeout", "500", "--fmu-timeout", "6"], tmp_path, timeout=300)
    assert rc == 1 and "timed out after 6 s (the time limit of one FMU's checks" in out, out + err


@pytest.mark.campaign
def test_a_background_process_of_the_fmu_is_killed(fmu_paths, tmp_path):
    fmu = mutate(fmu_paths["VgaActuator"], tmp_path / "background.fmu", append=BACKGROUND)
    pidfile = tmp_path / "pids"
    rc, out, err = check([fmu, "--quick"], tmp_path, env={"VGA_FMU_TEST_PIDFILE": str(pidfile)}, timeout=300)
    if not pidfile.exists():  # --quick loads nothing: the full check imports the FMU's module
        rc, out, err = check([fmu], tmp_path, env={"VGA_FMU_TEST_PIDFILE": str(pidfile)}, timeout=300)
    assert rc == 0, out + err
    pids = [int(x) for x in pidfile.read_text().split()]
    assert pids and not any(_alive(p) for p in pids), pids


@pytest.mark.campaign
def test_a_crashing_child_names_the_check_that_was_running(fmu_paths, tmp_path):
    fmu = mutate(fmu_paths["VgaActuator"], tmp_path / "crash.fmu", append=CRASH_AT_THIRD_INSTANCE)
    junit = tmp_path / "j.xml"
    rc, out, err = check([fmu, "--junit", junit], tmp_path, timeout=300)
    assert rc == 1, out + err
    crashed = [line for line in out.splitlines() if "killed by SIGSEGV while behaviour." in line]
    assert len(crashed) == 1 and crashed[0].startswith("ERROR  behaviour."), out
    assert "skipped" in out and not out.count("\n0 skipped"), out
    assert any("SIGSEGV" in m for m in junit_errors(junit).values())


@pytest.mark.campaign
def test_a_failing_do_step_leaves_no_temporary_files(fmu_paths, tmp_path):
    fmu = mutate(fmu_paths["VgaActuator"], tmp_path / "raises.fmu", append=RAISES_IN_DO_STEP)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    junit = tmp_path / "j.xml"
    rc, out, err = check([fmu, "-v", "--junit", junit], tmp_path, env={"TMPDIR": str(scratch)}, timeout=300)
    assert rc == 1 and "Traceback" not in out + err, out + err
    # no call to the FMU after its fmi2Fatal (pythonfmu's process would die at the next instantiation): each
    # check after one that met it runs in a fresh process, and each one that meets it fails with the cause
    assert "the check process" not in out and " 0 errors, 0 skipped" in out, out
    failed = [x for x in out.splitlines() if x.startswith("FAIL   behaviour.")]
    assert {x.split()[1] for x in failed} >= {"behaviour.static_hold", "behaviour.state_restore",
                                              "behaviour.reset", "behaviour.two_instances"}, out
    assert all("fmi2DoStep at t = 0.05 s returned fmi2Fatal" in x and "a foreign FMU's bug" in x for x in failed), out
    assert not junit_errors(junit)
    assert list(scratch.iterdir()) == []
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "reference", str(fmu), "-o", "ref"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300, env=dict(os.environ, TMPDIR=str(scratch)))
    assert p.returncode == 1 and "the run failed" in p.stderr, p.stdout + p.stderr
    assert list(scratch.iterdir()) == []


def _sandbox_works() -> bool:
    if shutil.which("bwrap") is None:
        return False
    p = subprocess.run(["bwrap", "--ro-bind", "/", "/", "--unshare-net", "--unshare-pid", "true"],
                       capture_output=True)
    return p.returncode == 0


@pytest.mark.campaign
@pytest.mark.skipif(not _sandbox_works(), reason="bubblewrap (bwrap) missing or without namespaces here")
def test_the_sandbox_keeps_the_fmu_in_its_folder_and_off_the_network(fmu_paths, tmp_path):
    fmu = mutate(fmu_paths["VgaActuator"], tmp_path / "reaches_out.fmu", append=REACHES_OUT)
    outside = tmp_path / "outside" / "evil.txt"
    outside.parent.mkdir()
    with socket.socket() as srv:
        srv.bind(("127.0.0.1", 0))
        srv.listen(64)
        srv.setblocking(False)
        env = {"VGA_FMU_TEST_OUTSIDE": str(outside), "VGA_FMU_TEST_PORT": str(srv.getsockname()[1])}

        def connections() -> int:
            n = 0
            while True:
                try:
                    srv.accept()[0].close()
                    n += 1
                except BlockingIOError:
                    return n

        rc, out, err = check([fmu], tmp_path, env=env)
        assert rc == 0, out + err
        assert outside.is_file() and connections() > 0  # without --sandbox an FMU can do what its user can
        outside.unlink()
        rc, out, err = check([fmu, "--sandbox"], tmp_path, env=env)
        assert rc == 0, out + err
        assert not outside.exists() and connections() == 0


# --- the reference options ---------------------------------------------------------------------------

@pytest.mark.campaign
@pytest.mark.parametrize("key, value", [("StepSize", "1e-300"), ("StopTime", "1e9")])
def test_a_reference_of_too_many_steps_is_refused(fmu_paths, tmp_path, key, value):
    from vga_fmu.reference import MAX_STEPS

    fmu = fmu_paths["Skyhook"]
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "reference", str(fmu), "-o", "ref"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    opt = tmp_path / "ref" / "Skyhook_ref.opt"
    opt.write_text("".join(f"{k}, {value}\n" if k == key else f"{k}, {v}\n" for k, v in
                           (line.split(", ") for line in opt.read_text().splitlines())))
    rc, out, err = check([fmu, "--quick", "--reference", tmp_path / "ref", "--timeout", "120"], tmp_path)
    assert rc == 1, out + err
    line = next(x for x in out.splitlines() if x.startswith("ERROR  reference"))
    assert f"more than the {MAX_STEPS:,}" in line and "timed out" not in line, line


# --- the JUnit target ---------------------------------------------------------------------------------

@pytest.mark.parametrize("target", ["folder", "/dev/null", "/dev/full"])
def test_junit_onto_a_folder_or_a_device_is_refused(fmu_paths, tmp_path, target):
    path = tmp_path if target == "folder" else Path(target)
    if target != "folder" and not (path.exists() and stat.S_ISCHR(os.stat(path).st_mode)):
        pytest.skip(f"{target} is not a device node here (something replaced it)")
    before = os.stat(path)
    rc, out, err = check([fmu_paths["Skyhook"], "--quick", "--junit", path], tmp_path)
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, (out, err)
    assert str(path) in err and ("folder" in err or "not a regular file" in err), err
    after = os.stat(path)
    assert stat.S_IFMT(after.st_mode) == stat.S_IFMT(before.st_mode) and after.st_ino == before.st_ino


def test_a_full_disk_under_the_junit_is_one_message(tmp_path, monkeypatch, capsys):
    import argparse

    import vga_fmu.files as files
    from vga_fmu.cli.check import cmd_check

    def full(path, data):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(files, "write_bytes_atomic", full)
    args = argparse.Namespace(fmus=[], contract=None, quick=True, reference=None, junit=str(tmp_path / "j.xml"),
                              verbose=False, timeout=10.0, fmu_timeout=60.0, sandbox=False)
    assert cmd_check(args) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and str(tmp_path / "j.xml") in err and len(err.splitlines()) == 1


# --- the printed report -------------------------------------------------------------------------------

@pytest.mark.campaign
def test_the_report_is_short_by_default_and_names_statuses(fmu_paths, tmp_path):
    fmus = [fmu_paths["VgaActuator"], fmu_paths["Skyhook"]]
    junit = tmp_path / "j.xml"
    rc, out, err = check([*fmus, "--junit", junit], tmp_path)
    assert rc == 0, out + err
    lines = out.splitlines()
    assert len(lines) <= 3 * len(fmus) + 2 and not any(x.startswith("PASS") for x in lines), out
    # one time in both places: each FMU's and the whole run's, as printed, in the JUnit
    printed = [float(x.rsplit(" in ", 1)[1].split()[0]) for x in lines if " skipped in " in x]
    root = ET.parse(junit).getroot()
    assert [round(float(s.get("time")), 1) for s in root] == printed[:-1], (printed, out)
    assert round(float(root.get("time")), 1) == printed[-1]
    rc, out, err = check([fmu_paths["VgaActuator"], "-v"], tmp_path)
    assert rc == 0, out + err
    assert sum(x.startswith("PASS") for x in out.splitlines()) > 50
    ranges = [x for x in out.splitlines() if x.startswith("PASS   behaviour.input_range.")]
    assert ranges and all("fmi2Discard" in x or "fmi2Error" in x for x in ranges), ranges
    assert not any("statuses 2" in x for x in out.splitlines())


def test_a_missing_file_is_no_such_file_and_the_help_is_clean(tmp_path):
    rc, out, err = check(["missing.fmu", "--quick"], tmp_path)
    assert rc == 2 and "missing.fmu: no such file" in out, out + err
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", "--help"], capture_output=True, text=True)
    assert p.returncode == 0 and "``" not in p.stdout and "--timeout" in p.stdout and "--sandbox" in p.stdout


def test_junit_escapes_what_xml_forbids(tmp_path):
    bad = "form\x0cfeed, esc\x1b[31m, vertical\x0btab, nul\x00"
    xml = junit_xml([(f"suite {bad}", [CheckResult(f"expect.{bad}", "fail", "1 N", "<= 0 N", bad),
                                       CheckResult("e", "error", message=bad), CheckResult("s", "skip", message=bad)])])
    root = ET.fromstring(xml)  # well-formed
    case = root.find("testsuite/testcase")
    assert case.find("failure").get("message") == xml_text(bad) == "form\\x0cfeed, esc\\x1b[31m, vertical\\x0btab, nul\\x00"
    # a file name with a vertical tab given to check: the JUnit still parses
    junit = tmp_path / "j.xml"
    rc, out, err = check(["odd\x0bname.fmu", "--quick", "--junit", junit], tmp_path)
    assert rc == 2, out + err
    assert "odd\\x0bname.fmu" in ET.parse(junit).getroot().find("testsuite").get("name")


# --- the archive check itself (small archives, no FMU) ------------------------------------------------

MD = (b'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">'
      b'<CoSimulation modelIdentifier="M"/><ModelVariables/></fmiModelDescription>')


def _zip(path, members, md=MD):
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", md)
        for m in members:
            z.writestr(m if isinstance(m, zipfile.ZipInfo) else zipfile.ZipInfo(m[0]),
                       m[1] if isinstance(m, tuple) else b"")
    return path


def test_archive_check_refuses_links_double_names_big_and_doctype(tmp_path):
    from vga_fmu.fmi import archive

    assert archive.check_archive(_zip(tmp_path / "ok.fmu", [("resources/a.txt", b"a")]))
    link = zipfile.ZipInfo("resources/link")
    link.external_attr = 0o120777 << 16
    cases = {
        "link": ([link], None, "is a symbolic link"),
        "file-folder": ([("resources/x", b"f"), ("resources/x/y", b"g")], None, "is a file and a folder"),
        "doctype": ([], MD.replace(b"?>\n", b'?>\n<!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]>'),
                    "document type declaration"),
        "big": ([], MD.replace(b"<ModelVariables/>", b"<ModelVariables>" + b" " * (archive.MAX_MODEL_DESCRIPTION_BYTES)
                                  + b"</ModelVariables>"), "refused before parsing"),
    }
    for name, (members, md, words) in cases.items():
        with pytest.raises(archive.ArchiveError, match=words):
            archive.check_archive(_zip(tmp_path / f"{name}.fmu", members, md or MD))
    with pytest.raises(archive.ArchiveError, match="no such file"):
        archive.check_archive(tmp_path / "missing.fmu")
    os.mkfifo(tmp_path / "fifo.fmu")  # nobody writes it: reading would wait for ever
    (tmp_path / "zero.fmu").symlink_to("/dev/zero")  # reading would never end
    for name in ("fifo.fmu", "zero.fmu"):
        with pytest.raises(archive.ArchiveError, match="not a regular file"):
            archive.check_archive(tmp_path / name)


def test_no_contract_is_loaded_by_a_path():
    from vga_fmu.contract import load

    for name in ("../../x", "../data/VgaActuator", "/etc/passwd"):
        with pytest.raises(KeyError, match="no contract named"):
            load(name)


def test_the_documented_limits_are_the_code_s():
    from vga_fmu.contract.cli import CHECK_TIMEOUT, FMU_TIMEOUT
    from vga_fmu.fmi.archive import MAX_MEMBERS, MAX_MODEL_DESCRIPTION_BYTES, MAX_UNPACKED_BYTES
    from vga_fmu.reference import MAX_STEPS

    text = (Path(__file__).resolve().parent.parent / "docs" / "contract.md").read_text()
    assert f"`--timeout SECONDS` (default {CHECK_TIMEOUT:g} s)" in text
    assert f"`--fmu-timeout SECONDS` (default {FMU_TIMEOUT:g} s)" in text
    assert f"more than {MAX_STEPS:,} output steps".replace(",", " ") in text
    assert f"over {MAX_MODEL_DESCRIPTION_BYTES >> 20} MiB" in text
    assert f"{MAX_UNPACKED_BYTES >> 30} GiB unpacked or {MAX_MEMBERS:,} members".replace(",", " ") in text
