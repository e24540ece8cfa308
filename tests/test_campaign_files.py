"""The files a user names, read and written: devices, FIFOs, folders, full disks, huge scenarios.

A third fault campaign, as a CI job meets it: a path given to a command (a scenario's table file,
either CSV of ``compare``, a result folder's ``summary.json``, an output path of ``--junit``,
``export-ssp -o``, ``build -o``) may be ``/dev/zero``, a FIFO nobody writes, a folder or a device
node, and a disk may be full. Each case is

* ``clear``: refused with exit 2 and one message naming the path, nothing replaced, nothing left;
* ``silent``: accepted (a device node replaced by a regular file, a FIFO read as empty);
* ``crash``: a traceback; ``hang``: reading forever (a FIFO, /dev/zero).

In-process cases use ``/dev/null`` (a device that ends at once) and FIFOs that a guard thread
opens for writing after a few seconds, so that code that would block returns (and fails the test)
instead of hanging; the ``/dev/zero`` and full-disk cases run in a child process under a memory
limit and a time limit (``campaign``).
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml

from vga_fmu.cli import main

ROOT = Path(__file__).resolve().parent.parent
FIG11 = ROOT / "scenarios" / "fig11_force_tracking.yaml"


class FifoGuard:
    """A FIFO at ``path``; if someone opens it for reading and blocks, the guard opens the write end
    after ``after`` seconds and closes it (the reader then sees an empty file instead of hanging)."""

    def __init__(self, path: Path, after: float = 5.0):
        self.path = path
        os.mkfifo(path)
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, args=(after,), daemon=True)
        self._t.start()

    def _run(self, after):
        if self._stop.wait(after):
            return
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_NONBLOCK)  # ENXIO if no reader: nothing blocks
            os.close(fd)
        except OSError:
            pass

    def close(self):
        self._stop.set()
        self._t.join()

    def is_fifo(self) -> bool:
        return stat.S_ISFIFO(os.lstat(self.path).st_mode)


@pytest.fixture
def fifo(tmp_path):
    g = FifoGuard(tmp_path / "pipe")
    yield g
    g.close()


def _set_table(path) -> list[str]:
    return ["--set", f"inputs.force.F_ref={{table: {{file: {path}}}}}"]


# --- reading: scenario table files (validate, run) --------------------------------------------

@pytest.mark.parametrize("kind", ["device", "symlink-to-device", "folder"])
def test_validate_refuses_a_table_file_that_is_not_a_regular_file(kind, tmp_path, capsys):
    path = {"device": Path("/dev/null"), "folder": tmp_path}.get(kind)
    if kind == "symlink-to-device":
        path = tmp_path / "table.csv"
        path.symlink_to("/dev/null")
    assert main(["validate", str(FIG11)] + _set_table(path)) == 2
    err = capsys.readouterr().err
    assert f"inputs.force.F_ref.table.file: {path}:" in err
    assert ("a character device" if kind != "folder" else "a folder") in err and "not a regular file" in err


def test_validate_refuses_a_fifo_table_file_without_waiting(fifo, capsys):
    assert main(["validate", str(FIG11)] + _set_table(fifo.path)) == 2
    err = capsys.readouterr().err
    assert f"{fifo.path}: a FIFO (named pipe), not a regular file" in err


def test_a_table_file_over_the_bound_is_refused_unread(tmp_path, capsys, monkeypatch):
    import vga_fmu.files as files

    table = tmp_path / "f.csv"
    table.write_text("t,F\n" + "".join(f"{i * 0.01},{3433.5}\n" for i in range(100)))
    assert main(["validate", str(FIG11)] + _set_table(table)) == 0
    monkeypatch.setattr(files, "MAX_TABLE_BYTES", 1000)
    assert main(["validate", str(FIG11)] + _set_table(table)) == 2
    assert f"{table}: {table.stat().st_size / 1024:.4g} KiB, larger than the 1000 bytes a table file may be" \
        in capsys.readouterr().err


def test_a_scenario_or_sweep_file_that_is_a_fifo_is_refused(fifo, capsys):
    assert main(["validate", str(fifo.path)]) == 2
    assert "a FIFO (named pipe), not a regular file" in capsys.readouterr().err
    assert main(["sweep", str(fifo.path)]) == 2
    assert "a FIFO (named pipe), not a regular file" in capsys.readouterr().err


# --- reading: compare's CSVs, report's summary.json -------------------------------------------

def _ref_files(folder: Path) -> tuple[Path, Path]:
    ref = folder / "M_ref.csv"
    ref.write_text('"time","y"\n' + "".join(f"{i * 0.1!r},{float(i)!r}\n" for i in range(11)))
    (folder / "M_ref.opt").write_text("StartTime, 0.0\nStopTime, 1.0\nStepSize, 0.1\nRelTol, 0.0001\n")
    res = folder / "res.csv"
    res.write_text(ref.read_text())
    return ref, res


@pytest.mark.parametrize("which", ["result", "reference"])
@pytest.mark.parametrize("kind", ["device", "fifo"])
def test_compare_refuses_a_csv_that_is_not_a_regular_file(which, kind, tmp_path, capsys):
    ref, res = _ref_files(tmp_path)
    guard = None
    if kind == "device":
        bad = Path("/dev/null")
    else:
        guard = FifoGuard(tmp_path / "pipe.csv")
        bad = guard.path
    try:
        argv = ["compare", str(bad if which == "result" else res), str(bad if which == "reference" else ref)]
        if which == "reference":
            argv += ["--opt", str(tmp_path / "M_ref.opt")]
        assert main(argv) == 2
    finally:
        if guard:
            guard.close()
    err = capsys.readouterr().err
    assert f"{bad}: a " in err and "not a regular file" in err


def test_report_refuses_a_summary_json_that_is_a_device(tmp_path, capsys):
    (tmp_path / "summary.json").symlink_to("/dev/null")
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'summary.json'}: a character device, not a regular file" in err


# --- writing: output paths that are not regular files -----------------------------------------

def test_compare_junit_onto_a_fifo_or_a_folder_is_refused_and_kept(fifo, tmp_path, capsys):
    ref, res = _ref_files(tmp_path)
    assert main(["compare", str(res), str(ref), "--junit", str(fifo.path)]) == 2
    assert f"{fifo.path}: a FIFO (named pipe), not a regular file" in capsys.readouterr().err
    assert fifo.is_fifo()
    folder = tmp_path / "junit"
    folder.mkdir()
    assert main(["compare", str(res), str(ref), "--junit", str(folder)]) == 2
    assert f"{folder}: a folder, not a regular file" in capsys.readouterr().err
    assert folder.is_dir() and not list(folder.iterdir())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["M_ref.csv", "M_ref.opt", "junit", "pipe", "res.csv"]


@pytest.mark.skipif(os.geteuid() != 0, reason="replacing /dev/null takes root (as many CI containers run)")
def test_compare_junit_dev_null_keeps_the_device(tmp_path, capsys):
    ref, res = _ref_files(tmp_path)
    assert main(["compare", str(res), str(ref), "--junit", "/dev/null"]) == 2
    assert "/dev/null: a character device, not a regular file" in capsys.readouterr().err
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_the_junit_writer_refuses_a_fifo(fifo):
    from vga_fmu.checks import CheckResult, write_junit
    from vga_fmu.files import OutputFileError

    with pytest.raises(OutputFileError, match="a FIFO"):
        write_junit(fifo.path, [("s", [CheckResult("a", "pass")])])
    assert fifo.is_fifo()


def test_export_ssp_onto_a_fifo_is_refused(fmu_paths, fifo, capsys):
    fmu_dir = Path(next(iter(fmu_paths.values()))).parent
    bump = ROOT / "scenarios" / "quarter_car_bump.yaml"
    assert main(["export-ssp", str(bump), "-o", str(fifo.path), "--fmu-dir", str(fmu_dir)]) == 2
    assert f"{fifo.path}: a FIFO (named pipe), not a regular file" in capsys.readouterr().err
    assert fifo.is_fifo() and sorted(p.name for p in fifo.path.parent.iterdir()) == ["pipe"]


def test_a_full_disk_is_one_message_naming_the_path(tmp_path, capsys, monkeypatch):
    """ENOSPC at the rename (as at any write): one message, exit 2, no temporary file left."""
    import errno

    ref, res = _ref_files(tmp_path)
    real = os.replace

    def full(src, dst, *a, **k):
        if str(dst).endswith("out.xml"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", full)
    out = tmp_path / "out.xml"
    assert main(["compare", str(res), str(ref), "--junit", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{out}: cannot write: no space left on the device" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["M_ref.csv", "M_ref.opt", "res.csv"]


# --- report.html: what it embeds, what it escapes, what it refuses ------------------------------

PNG = b"\x89PNG\r\n\x1a\n" + b"secret-bytes-of-the-user" * 4


def _run_folder(folder: Path, **summary) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    s = {"scenario": "s", "metrics": {"m": 1.0}, "metric_definitions": {"m": {"unit": "N"}},
         "provenance": {"fmus": {}}, "files": ["summary.json"]}
    s.update(summary)
    (folder / "summary.json").write_text(json.dumps(s))
    return folder


def test_report_embeds_only_files_inside_its_folder(tmp_path, capsys):
    import base64

    secret = tmp_path / "secret.png"
    secret.write_bytes(PNG)
    run = tmp_path / "run"
    run.mkdir()
    (run / "link.png").symlink_to(secret)
    (run / "own.png").write_bytes(b"\x89PNG\r\n\x1a\nown")
    _run_folder(run, files=["summary.json", "../secret.png", str(secret), "link.png", "own.png"])
    assert main(["report", str(run)]) == 0
    page = (run / "report.html").read_text()
    assert base64.b64encode(PNG).decode() not in page
    assert base64.b64encode(b"\x89PNG\r\n\x1a\nown").decode() in page
    assert "Not embedded (outside this result folder)" in page and "link.png" in page


def test_report_escapes_characters_a_document_may_not_hold(tmp_path):
    from vga_fmu.report import _FORBIDDEN

    bad = "name\x0cwith\x1bcontrols\x00\x7f"
    run = _run_folder(tmp_path / "run", scenario=bad, description=bad,
                      expectations=[{"name": bad, "status": "fail", "message": bad}])
    assert main(["report", str(run)]) == 0
    page = (run / "report.html").read_text()
    assert not _FORBIDDEN.search(page)
    assert "name\\x0cwith\\x1bcontrols\\x00\\x7f" in page


@pytest.mark.parametrize("bad", [
    {"metrics": ["m", 1.0]},
    {"metrics": "m=1"},
    {"metrics": None},
    {"metric_definitions": ["m"]},
    {"metric_definitions": {"m": "N"}},
    {"provenance": ["x"]},
    {"provenance": "x"},
    {"provenance": {"fmus": ["VgaDrive"]}},
    {"provenance": {"fmus": {"VgaDrive": "fmus/VgaDrive.fmu"}}},
    {"files": "a.png"},
], ids=lambda d: "-".join(f"{k}={type(v).__name__}" for k, v in d.items()))
def test_report_on_a_summary_with_wrong_types_is_one_message(bad, tmp_path, capsys):
    run = _run_folder(tmp_path / "run", **bad)
    assert main(["report", str(run)]) == 2
    err = capsys.readouterr().err
    key = next(iter(bad))
    assert err.startswith("vga-fmu report: ") and f"summary.json: {key}" in err and "must be" in err
    assert len(err.strip().splitlines()) == 1 and not (run / "report.html").exists()


# --- validate at scale --------------------------------------------------------------------------

def _many_connections(path: Path, n: int) -> Path:
    doc = yaml.safe_load(FIG11.read_text())
    doc.pop("expect", None)
    half = n // 2
    doc["connections"] = ([{"from": "drive.gamma", "to": "angle.gamma"}] * half
                          + [{"from": "drive.gamma", "to": f"angle.nope{i % 3}"} for i in range(n - half)])
    path.write_text(yaml.safe_dump(doc))
    return path


def test_repeated_connection_problems_are_named_once_each(tmp_path, capsys):
    scen = _many_connections(tmp_path / "many.yaml", 3000)
    assert main(["validate", str(scen)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert lines[0] == "4 problems in the scenario:", lines[:3]
    assert "connections[0].to: angle.gamma is already fed by wiring.connections[2]" in lines[1]
    assert "[and 1499 more with the same problem: connections[1].to, connections[2].to, connections[3].to, ...]" \
        in lines[1]
    for k, line in enumerate(lines[2:]):
        assert f"connections[{1500 + k}].to: VgaAngleController has no variable 'nope{k}'" in line
        assert "[and 499 more with the same problem" in line


def test_many_distinct_connection_problems_are_capped_with_a_count(tmp_path, capsys):
    doc = yaml.safe_load(FIG11.read_text())
    doc["connections"] = [{"from": "drive.gamma", "to": f"angle.x{i}"} for i in range(500)]
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(doc))
    assert main(["validate", str(tmp_path / "s.yaml")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[0] == "21 problems in the scenario:"
    assert lines[-1].endswith("connections: 480 more distinct problems in 480 more entries, not listed "
                              "(the first 20 are above)")


@pytest.mark.campaign
def test_validate_of_a_hundred_thousand_connections_ends(tmp_path):
    """10^5 connections (half duplicates, half to inputs that do not exist): a few seconds of CPU
    (the limit here is a hang guard: before, this ran past 600 s)."""
    scen = _many_connections(tmp_path / "big.yaml", 100_000)
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "validate", str(scen)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 2 and p.stderr.startswith("4 problems in the scenario:"), p.stderr[-2000:]
    assert "[and 49999 more with the same problem" in p.stderr


# --- the same in a child process: /dev/zero under a memory limit, a full tmpfs -----------------

_LIMITED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 31, 1 << 31))
from vga_fmu.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _limited(argv, cwd, timeout=120):
    return subprocess.run([sys.executable, "-c", _LIMITED] + [str(a) for a in argv], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.campaign
@pytest.mark.parametrize("case", ["validate", "run", "compare-result", "compare-reference", "report"])
def test_dev_zero_is_refused_not_read(case, tmp_path):
    ref, res = _ref_files(tmp_path)
    zero = tmp_path / "zero.csv"
    zero.symlink_to("/dev/zero")
    argv = {"validate": ["validate", FIG11] + _set_table("/dev/zero"),
            "run": ["run", FIG11, "--out", tmp_path / "out", "--no-plots"] + _set_table(zero),
            "compare-result": ["compare", zero, ref],
            "compare-reference": ["compare", res, zero, "--opt", tmp_path / "M_ref.opt"],
            "report": ["report", tmp_path / "rep"]}[case]
    if case == "report":
        (tmp_path / "rep").mkdir()
        (tmp_path / "rep" / "summary.json").symlink_to("/dev/zero")
    p = _limited(argv, tmp_path)
    assert p.returncode == 2, p.stderr[-2000:]
    assert "a character device, not a regular file" in p.stderr and "Traceback" not in p.stderr


def _can_mount_tmpfs() -> bool:
    try:
        return subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs -o size=16k tmpfs /mnt"],
                              capture_output=True, timeout=30).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


@pytest.mark.campaign
@pytest.mark.skipif(not _can_mount_tmpfs(), reason="needs a mount namespace (unshare -m, root)")
@pytest.mark.parametrize("case", ["build", "export-ssp", "compare-junit"])
def test_a_full_disk_ends_in_one_message(case, tmp_path, fmu_paths):
    """A 16 KiB tmpfs in a private mount namespace (nothing outside it sees the mount)."""
    ref, res = _ref_files(tmp_path)
    fmu_dir = Path(next(iter(fmu_paths.values()))).parent
    mnt = tmp_path / "full"
    mnt.mkdir()
    target = {"build": mnt / "fmus", "export-ssp": mnt / "x.ssp", "compare-junit": mnt / "j.xml"}[case]
    cmd = {"build": f"{sys.executable} -m vga_fmu.cli build VgaDrive -o {target}",
           "export-ssp": f"{sys.executable} -m vga_fmu.cli export-ssp {ROOT / 'scenarios' / 'quarter_car_bump.yaml'}"
                         f" -o {target} --fmu-dir {fmu_dir}",
           "compare-junit": f"{sys.executable} -m vga_fmu.cli compare {res} {ref} --junit {target}"}[case]
    script = (f"mount -t tmpfs -o size=16k tmpfs {mnt} && (head -c 1M /dev/zero > {mnt}/fill 2>/dev/null; "
              f"{cmd}; echo rc=$?; ls -A {mnt} {target.parent})")
    p = subprocess.run(["unshare", "-m", "sh", "-c", script], capture_output=True, text=True, timeout=600)
    assert "rc=2" in p.stdout, p.stdout + p.stderr[-3000:]
    assert "no space left on the device" in p.stderr and "Traceback" not in p.stderr
    listing = p.stdout.split("rc=2", 1)[1].split()
    assert not [n for n in listing if n.endswith(".tmp") or n.startswith(".")], listing


# --- sweep --dask -------------------------------------------------------------------------------

def _sweep_file(tmp_path: Path) -> Path:
    path = tmp_path / "kin.yaml"
    path.write_text(yaml.safe_dump({"name": "kin", "point": "vga_fmu.sweep:kinematics_point",
                                    "grid": {"alpha_deg": [0.0], "gamma_deg": [0.0, 30.0]}}))
    return path


@pytest.mark.parametrize("address", ["127.0.0.1", "", "garbage://x", "tcp://:8786", "tcp://h:port"])
def test_sweep_refuses_a_dask_address_that_is_not_one(address, tmp_path, capsys):
    assert main(["sweep", str(_sweep_file(tmp_path)), "--out", str(tmp_path / "o"), "--dask", address]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vga-fmu sweep: --dask") and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "o").exists()


_SILENT = """
import socket, sys, threading
s = socket.socket(); s.bind(("127.0.0.1", 0)); s.listen(16)
held = []
def accept():
    while True:
        held.append(s.accept()[0])
threading.Thread(target=accept, daemon=True).start()
import vga_fmu.sweep.executors as ex
ex.DASK_CONNECT_TIMEOUT = 3.0
from vga_fmu.cli import main
sys.exit(main(["sweep", sys.argv[1], "--out", sys.argv[2], "--dask", f"tcp://127.0.0.1:{s.getsockname()[1]}"]))
"""


@pytest.mark.campaign
def test_a_dask_scheduler_that_never_answers_times_out(tmp_path):
    p = subprocess.run([sys.executable, "-c", _SILENT, str(_sweep_file(tmp_path)), str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 1, p.stderr[-2000:]
    assert "did not answer within 3 s" in p.stderr and "Traceback" not in p.stderr
