"""Hostile FMU archives through every command that opens an FMU: one archive check, one refusal.

Each hostile copy of the built ``VgaDrive.fmu`` (tests/test_campaign_archives.py's six, and a
modelIdentifier climbing out of the FMU, a symbolic-link member with a member under it, a file and a
folder of one name, a model description of a million variables, an entity bomb and an external
entity) is given to ``run``, ``validate`` and ``export-ssp`` (as a scenario's drive FMU) and to
``check``, ``check --quick``, ``reference``, ``host-env --check`` and ``info`` (as the FMU itself),
each in a fresh interpreter, beside files of the user's, with TMPDIR in the case's folder. Every
command must refuse it the same way: exit 1 or 2, no traceback, the very message of
:func:`vga_fmu.fmi.archive.check_archive` (naming the member or the attribute), nothing written
outside the case's folder, the user's files as they were, no temporary folder left.

Also: a ``modelName`` of ``../../x`` loads no contract and writes no reference outside its folder,
and ``check`` and ``reference`` work from a TMPDIR holding ``é`` or ``%20``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml
from test_campaign_archives import OUTSIDE, USER_FILES, _copy, _files, make_cases

TIME_LIMIT = 180
COMMANDS = ("run", "validate", "export-ssp", "check", "check-quick", "reference", "host-env", "info")
CLIMB = "../../../../../../../../tmp/x/outside/evil_lib"


def _with_doctype(doctype: bytes):
    def edit(data: bytes) -> bytes:
        head, sep, rest = data.partition(b"?>")
        rest = rest.replace(b'description="', b'description="&e; ', 1)
        return head + sep + b"\n" + doctype + rest
    return edit


def _bomb() -> bytes:
    """A billion laughs: e expands to 10**9 characters through nine levels of ten."""
    ents, prev = [b'<!ENTITY a "aaaaaaaaaa">'], b"a"
    for c in (bytes([x]) for x in b"bcdefghi"):
        ents.append(b'<!ENTITY %s "%s">' % (c, (b"&" + prev + b";") * 10))
        prev = c
    return b"<!DOCTYPE fmiModelDescription [" + b"".join(ents) + b'<!ENTITY e "&i;">]>'


BOMB = _bomb()
EXTERNAL = b'<!DOCTYPE fmiModelDescription [<!ENTITY e SYSTEM "file:///etc/passwd">]>'


def _many_variables(data: bytes) -> bytes:
    start = data.index(b"<ModelVariables>") + len(b"<ModelVariables>")
    extra = b"".join(b'<ScalarVariable name="x%d" valueReference="%d" causality="local"><Real/></ScalarVariable>'
                     % (k, 100000 + k) for k in range(1_000_000))
    return data[:start] + extra + data[start:]


def make_more_cases(drive: Path, folder: Path) -> list[tuple]:
    """The cases of this module beyond tests/test_campaign_archives.py's: (id, file name, named)."""
    out = []

    def add(cid, extra=(), edit=None, named="", attrs=None):
        path = folder / f"{cid}.fmu"
        _copy(drive, path, extra, edit)
        if attrs:  # set member attributes (a symbolic link's mode) in a second pass
            tmp = path.with_suffix(".tmp")
            with zipfile.ZipFile(path) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
                for item in zin.infolist():
                    if item.filename in attrs:
                        item.external_attr = attrs[item.filename]
                    zout.writestr(item, zin.read(item.filename))
            tmp.replace(path)
        out.append((cid, path.name, named))

    add("model-identifier-climb", edit=lambda b: b.replace(b'modelIdentifier="VgaDrive"',
                                                           f'modelIdentifier="{CLIMB}"'.encode()),
        named=CLIMB)
    add("symlink-with-member", [("resources/link", b"/tmp"), ("resources/link/evil.txt", b"x")],
        named="resources/link", attrs={"resources/link": (0o120777 << 16)})
    add("file-and-folder", [("resources/same", b"file"), ("resources/same/under.txt", b"x")],
        named="resources/same")
    add("million-variables", edit=_many_variables, named="modelDescription.xml")
    add("entity-bomb", edit=_with_doctype(BOMB), named="document type declaration")
    add("external-entity", edit=_with_doctype(EXTERNAL), named="document type declaration")
    return out


def _scenario(fmu_file: str) -> str:
    doc = {
        "name": "t", "wiring": "actuator",
        "components": {"drive": {"fmu": fmu_file}},
        "inputs": {"kinematics.alpha": 0.0, "force.F_ref": 3433.5},
        "simulation": {"stop_time": 0.01, "step": 1.0e-4},
        "record": {"variables": ["kinematics.F_act"]},
    }
    return yaml.safe_dump(doc, sort_keys=False)


def _argv(command: str, fmu_file: str, fmu_dir: Path) -> list[str]:
    base = [sys.executable, "-m", "vga_fmu.cli"]
    return {
        "run": base + ["run", "s.yaml", "--fmu-dir", str(fmu_dir), "--no-plots", "--quiet", "--out", "res"],
        "validate": base + ["validate", "s.yaml"],
        "export-ssp": base + ["export-ssp", "s.yaml", "-o", "s.ssp", "--fmu-dir", str(fmu_dir)],
        "check": base + ["check", fmu_file, "--timeout", "60"],
        "check-quick": base + ["check", "--quick", fmu_file],
        "reference": base + ["reference", fmu_file, "-o", "ref"],
        "host-env": base + ["host-env", "--check", "--fmu", fmu_file],
        "info": base + ["info", fmu_file],
    }[command]


def run_case(case, command: str, root: Path, fmu_dir: Path, expected: str) -> dict:
    cid, fmu_file, _named = case
    folder = root / f"{cid}-{command}" / "work"
    folder.mkdir(parents=True)
    tmpdir = folder.parent / "tmp"
    tmpdir.mkdir()
    for name, data in USER_FILES.items():
        (folder / name).write_bytes(data)
    (folder / fmu_file).write_bytes((root / "fmus" / fmu_file).read_bytes())
    (folder / "s.yaml").write_text(_scenario(fmu_file))
    user = _files(folder)
    env = dict(os.environ, TMPDIR=str(tmpdir))
    out = {"id": f"{cid}-{command}", "outcome": None, "lost": False, "output": "", "left": []}
    try:
        p = subprocess.run(_argv(command, fmu_file, fmu_dir), cwd=folder, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, errors="replace", timeout=TIME_LIMIT)
    except subprocess.TimeoutExpired:
        out["outcome"] = "hang"
    else:
        out["output"] = p.stdout[-3000:]
        if "Traceback" in p.stdout or p.returncode < 0 or p.returncode not in (0, 1, 2):
            out["outcome"] = "crash"
        elif p.returncode == 0:
            out["outcome"] = "silent"
        else:
            out["outcome"] = "clear" if expected in p.stdout else "unclear"
    now = _files(folder)
    outside = any((d / OUTSIDE).exists() for d in (folder.parent, folder.parent.parent)) or \
        Path("/tmp/x/outside").exists()
    out["lost"] = outside or any(now.get(k) != v for k, v in user.items())
    out["left"] = [p.name for p in tmpdir.iterdir()]
    return out


@pytest.fixture(scope="module")
def campaign(fmu_paths, tmp_path_factory):
    from vga_fmu.fmi.archive import ArchiveError, check_archive

    root = tmp_path_factory.mktemp("check-archives")
    (root / "fmus").mkdir()
    drive = Path(fmu_paths["VgaDrive"])
    cases = make_cases(drive, root / "fmus") + make_more_cases(drive, root / "fmus")
    fmu_dir = drive.parent
    results = {}
    for case in cases:
        path = root / "fmus" / case[1]
        with pytest.raises(ArchiveError) as e:
            check_archive(path)
        expected = str(e.value).split(": ", 1)[1]  # the message after the file's name
        assert case[2] in expected, (case, expected)
        for command in COMMANDS:
            r = run_case(case, command, root, fmu_dir, expected)
            r["expected"] = expected
            results[r["id"]] = r
    counts = {k: sum(r["outcome"] == k for r in results.values())
              for k in ("clear", "unclear", "silent", "crash", "hang")}
    counts["lost"] = sum(r["lost"] for r in results.values())
    print(f"\ncheck archive campaign: tried {len(results)} / " + " / ".join(f"{k} {v}" for k, v in counts.items()))
    return results


CASE_IDS = ("member-absolute", "member-backslash", "member-dotdot", "member-twice", "model-identifier-up",
            "member-2GiB", "model-identifier-climb", "symlink-with-member", "file-and-folder", "million-variables",
            "entity-bomb", "external-entity")


@pytest.mark.campaign
@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("cid", CASE_IDS)
def test_every_command_refuses_the_hostile_archive_alike(campaign, cid, command):
    r = campaign[f"{cid}-{command}"]
    assert r["outcome"] == "clear" and not r["lost"] and not r["left"], r


def _model_name_edit(data: bytes) -> bytes:
    return data.replace(b'modelName="VgaDrive"', b'modelName="../../x"', 1)


@pytest.mark.campaign
def test_a_model_name_that_climbs_names_no_contract_and_writes_nothing_outside(fmu_paths, tmp_path):
    """A modelName of ``../../x`` is not a path: check knows no such contract (x.json, beside the contracts'
    folder, is not loaded) and reference writes nothing outside its -o folder."""
    import vga_fmu.contract as contract

    data = Path(contract.__file__).parent / "data"
    planted = data.parent.parent / "x.json"  # where data/../../x.json would be read from
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    fmu = work / "climb.fmu"
    _copy(Path(fmu_paths["VgaDrive"]), fmu, md_edit=_model_name_edit)
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", "--quick", str(fmu)], cwd=work,
                       capture_output=True, text=True)
    assert p.returncode == 2 and "no contract named '../../x'" in p.stdout and "Traceback" not in p.stderr, \
        (p.stdout, p.stderr)
    assert not planted.exists()
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "reference", str(fmu), "-o", "out"], cwd=work,
                       capture_output=True, text=True)
    assert p.returncode == 2 and "modelName" in p.stderr and "Traceback" not in p.stderr, (p.stdout, p.stderr)
    assert sorted(x.name for x in tmp_path.rglob("*") if x.is_file()) == ["climb.fmu"]


@pytest.mark.campaign
@pytest.mark.parametrize("odd", ["caf\u00e9", "with%20escape"])
def test_check_and_reference_from_an_odd_temporary_folder(fmu_paths, tmp_path, odd):
    """A TMPDIR that pythonfmu cannot load from: the master's extraction picks a loadable folder for
    check and reference too (no SIGSEGV), and leaves nothing behind in it."""
    tmpdir = tmp_path / odd
    tmpdir.mkdir()
    env = dict(os.environ, TMPDIR=str(tmpdir))
    fmu = fmu_paths["Skyhook"]
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", str(fmu)], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "0 failed, 0 errors" in p.stdout
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "reference", str(fmu), "-o", "ref"], cwd=tmp_path,
                       env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    assert (tmp_path / "ref" / "Skyhook_ref.csv").is_file()
    assert list(tmpdir.iterdir()) == []
