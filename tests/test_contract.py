"""The published contracts (vga_fmu.contract) and ``vga-fmu check``, tested as a CI would use them.

``vga-fmu check`` runs in a fresh process from another folder, on the built FMUs
and on deliberately broken copies of VgaActuator (tests/mutants.py): each mutant
must be caught by the check meant for it, with a message naming the variable or
the property, and the exit status, the printed lines and the JUnit XML agree.
"""

import copy
import os
import subprocess
import sys
import uuid
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from mutants import MUTANTS, mutate

from vga_fmu import __version__
from vga_fmu.contract import interface_hash, load, names, publish, generate
from vga_fmu.contract.host import FmuFile
from vga_fmu.contract.interface import check_interface, claimed_contract
from vga_fmu.fmi.models import FMU_MODULES

ROOT = Path(__file__).resolve().parent.parent


def vga_fmu_check(args, cwd):
    """``vga-fmu check -v ARGS`` (every check listed) in a fresh process started in ``cwd``: (exit status,
    stdout)."""
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "check", "-v", *map(str, args)], cwd=cwd,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


def junit_cases(path):
    """{suite name: {case name: (status, message)}} from a JUnit XML file."""
    out = {}
    for suite in ET.parse(path).getroot():
        cases = out.setdefault(suite.get("name"), {})
        for case in suite:
            status, msg = "pass", ""
            for tag, st in (("failure", "fail"), ("error", "error"), ("skipped", "skip")):
                el = case.find(tag)
                if el is not None:
                    status, msg = st, el.get("message", "")
            cases[case.get("name")] = (status, msg)
    return out


def printed(stdout):
    """{FMU path: {check name: status}} from the printed lines."""
    out, cur = {}, None
    for line in stdout.splitlines():
        if line.startswith("== ") and not line.startswith("== all:"):
            cur = out.setdefault(line[3:], {})
        elif cur is not None and line[:5].strip() in ("PASS", "FAIL", "ERROR", "SKIP"):
            cur[line.split()[1]] = line[:5].strip().lower()
    return out


# --- the contract data ------------------------------------------------------------------------

def test_there_is_one_published_contract_per_fmu():
    assert names() == sorted(FMU_MODULES)


@pytest.mark.parametrize("name", list(FMU_MODULES))
def test_published_contract_is_the_one_of_the_slave_class(name):
    published = load(name)
    try:
        regenerated, _ = publish(generate(name), published, bump=False)
    except ValueError as e:
        pytest.fail(f"{e}: run python -m vga_fmu.contract --write --bump")
    assert regenerated == published, f"{name}: run python -m vga_fmu.contract --write"


@pytest.mark.parametrize("name", list(FMU_MODULES))
def test_interface_hash_belongs_to_the_version(name):
    """The data cannot change without its hash, nor its hash without a new version."""
    c = load(name)
    assert interface_hash(c) == c["interface_hash"], f"{name}: edited by hand? run python -m vga_fmu.contract --write"
    assert c["history"][-1] == {"version": c["version"], "interface_hash": c["interface_hash"]}
    versions = [tuple(map(int, h["version"].split("."))) for h in c["history"]]
    assert versions == sorted(set(versions))
    assert len({h["interface_hash"] for h in c["history"]}) == len(c["history"])


def test_versioning_rule():
    old, _ = publish(generate("Skyhook"), None, bump=False)
    assert old["version"] == "1.0"
    same, what = publish(generate("Skyhook"), old, bump=False)
    assert same == old and "unchanged" in what
    added = copy.deepcopy(generate("Skyhook"))
    added["variables"].append(dict(added["variables"][-1], name="F_extra"))
    with pytest.raises(ValueError, match="minor change: added F_extra.*--bump"):
        publish(added, old, bump=False)
    new, what = publish(added, old, bump=True)
    assert new["version"] == "1.1" and new["history"][0] == old["history"][0] and len(new["history"]) == 2
    changed = copy.deepcopy(added)
    changed["variables"][0]["unit"] = "km/h"
    newer, what = publish(changed, new, bump=True)
    assert newer["version"] == "2.0" and "major change" in what and ".unit" in what


def test_contract_data_is_package_data():
    import tomllib

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "data/*.json" in cfg["tool"]["setuptools"]["package-data"]["vga_fmu.contract"]


# --- the builds against the contract ----------------------------------------------------------

def test_every_built_fmu_keeps_its_contract_interface(fmu_paths):
    for name in FMU_MODULES:
        fmu = FmuFile(fmu_paths[name])
        results = check_interface(fmu, load(name))
        bad = [r for r in results if r.status != "pass"]
        assert not bad, [(r.name, r.message) for r in bad]
        claim = claimed_contract(fmu.xml)
        assert claim["version"] == load(name)["version"] and claim["interfaceHash"] == load(name)["interface_hash"]


@pytest.mark.e2e  # every behaviour check on twelve FMUs: 12 s
def test_vga_fmu_check_passes_every_shipped_fmu(fmu_paths, tmp_path):
    junit = tmp_path / "check.xml"
    rc, out = vga_fmu_check([*fmu_paths.values(), "--junit", junit], cwd=tmp_path)
    assert rc == 0, out
    assert "0 failed, 0 errors" in out.splitlines()[-2]
    cases = junit_cases(junit)
    assert len(cases) == len(FMU_MODULES)
    assert all(st in ("pass", "skip") for c in cases.values() for st, _ in c.values())
    va = next(c for s, c in cases.items() if s.startswith("VgaActuator"))
    for check in ("behaviour.static_hold", "behaviour.fig11_tracking", "behaviour.fig11_reference",
                  "behaviour.energy_balance", "behaviour.step_warning", "behaviour.input_range.F_ref",
                  "behaviour.state_restore", "behaviour.reset", "behaviour.two_instances", "behaviour.step_cost",
                  "interface.contract_version"):
        assert va[check][0] == "pass", (check, va[check])
    assert f"the FMU claims VgaActuator {load('VgaActuator')['version']}" in out


# --- the checker against mutants --------------------------------------------------------------

@pytest.mark.e2e  # a build and a check per mutant: 13 s
def test_every_mutant_is_caught_by_the_check_meant_for_it(fmu_paths, tmp_path):
    paths = {n: mutate(fmu_paths["VgaActuator"], tmp_path / f"{n}.fmu", xml=x, append=a)
             for n, (x, a, _, _) in MUTANTS.items()}
    junit = tmp_path / "mutants.xml"
    rc, out = vga_fmu_check([*paths.values(), "--junit", junit], cwd=tmp_path)
    assert rc == 1, out
    cases, lines = junit_cases(junit), printed(out)
    for name, (_, _, check, words) in MUTANTS.items():
        suite = next(c for s, c in cases.items() if s.endswith(f"({paths[name]})"))
        status, message = suite[check]
        assert status == "fail", (name, check, status, message)
        for w in words:
            assert w in message, (name, check, w, message)
        # the printed lines and the JUnit XML agree, case by case
        assert lines[str(paths[name])] == {k: v[0] for k, v in suite.items()}, name
    assert "FAIL   interface.variable.F_act" in out


def test_mutant_suite_fails_for_the_mutant_alone(fmu_paths, tmp_path):
    """The checks that catch the mutants pass on the unchanged copy (mutate with no change)."""
    plain = mutate(fmu_paths["VgaActuator"], tmp_path / "plain.fmu")
    rc, out = vga_fmu_check([plain], cwd=tmp_path)
    assert rc == 0, out


# --- exit status 2, --quick, --reference ------------------------------------------------------

def test_not_an_fmu_and_unknown_contract_exit_2(fmu_paths, tmp_path):
    bad = tmp_path / "bad.fmu"
    bad.write_text("not a zip")
    junit = tmp_path / "j.xml"
    rc, out = vga_fmu_check([bad, "--junit", junit], cwd=tmp_path)
    assert rc == 2 and "not an FMU" in out, out
    assert junit_cases(junit)[str(bad)]["fmu"][0] == "error"
    rc, out = vga_fmu_check([fmu_paths["Skyhook"], "--contract", "NoSuchFmu", "--quick"], cwd=tmp_path)
    assert rc == 2 and "no contract named 'NoSuchFmu'" in out, out


def test_quick_checks_the_interface_only(fmu_paths, tmp_path):
    rc, out = vga_fmu_check([fmu_paths["VgaActuator"], "--quick"], cwd=tmp_path)
    assert rc == 0, out
    assert "interface.variable.F_act" in out and "behaviour." not in out


def test_a_foreign_fmu_under_another_contract_is_checked_by_what_it_does(fmu_paths, tmp_path):
    rc, out = vga_fmu_check([fmu_paths["VgaDrive"], "--contract", "VgaActuator", "--quick"], cwd=tmp_path)
    assert rc == 1
    assert "FAIL   interface.variable.F_ref" in out and "input F_ref is missing" in out


def test_reference_results_are_reported(fmu_paths, tmp_path):
    """--reference DIR adds the comparison with reference results; an empty folder cannot pass."""
    rc, out = vga_fmu_check([fmu_paths["Skyhook"], "--quick", "--reference", tmp_path], cwd=tmp_path)
    assert rc == 1, out
    assert any(line.split()[0] in ("FAIL", "ERROR") and "reference" in line for line in out.splitlines()), out


# --- reproducible builds ----------------------------------------------------------------------

def _build(out, **env):
    """``vga-fmu build Skyhook --force -o OUT`` in a fresh process (a process that loaded an FMU
    cannot build it: pythonfmu's builder would find the loaded bundle's class)."""
    e = {k: v for k, v in os.environ.items() if k != "SOURCE_DATE_EPOCH"}
    e.update(env)
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "build", "Skyhook", "--force", "-o", str(out)],
                       env=e, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0, p.stdout
    return Path(out) / "Skyhook.fmu"


def test_builds_are_byte_identical_and_identifiable(tmp_path):
    a, b = _build(tmp_path / "a"), _build(tmp_path / "b")
    assert a.read_bytes() == b.read_bytes()
    root = ET.fromstring(zipfile.ZipFile(a).read("modelDescription.xml"))
    assert root.get("version") == __version__
    assert uuid.UUID(root.get("guid")).version == 5  # from the content, not time-based (1)
    assert root.get("generationDateAndTime") is None
    assert claimed_contract(ET.tostring(root))["version"] == load("Skyhook")["version"]
    assert {i.date_time for i in zipfile.ZipFile(a).infolist()} == {(1980, 1, 1, 0, 0, 0)}
    c = _build(tmp_path / "c", SOURCE_DATE_EPOCH="1700000000")
    assert {i.date_time for i in zipfile.ZipFile(c).infolist()} == {(2023, 11, 14, 22, 13, 20)}
    root_c = ET.fromstring(zipfile.ZipFile(c).read("modelDescription.xml"))
    assert root_c.get("generationDateAndTime") == "2023-11-14T22:13:20Z"
    assert root_c.get("guid") != root.get("guid")  # another content, another guid


def test_docs_list_every_check_with_its_bound_and_every_fmus_checks():
    from vga_fmu.contract.behaviour import CHECKS

    text = (ROOT / "docs" / "contract.md").read_text()
    for c in CHECKS.values():
        assert f"`behaviour.{c.name}" in text, c.name
    for part in CHECKS["static_hold"].bound, CHECKS["step_warning"].bound, "<= 3 x", "<= 2 N RMS", "<= 10 N RMS":
        assert part in text.replace("\\|", "|"), part
    rows = {line.split("|")[1].strip(): line.split("|")[-2].strip() for line in text.splitlines()
            if line.startswith("| `") and line.count("|") == 6}
    for name in FMU_MODULES:  # a row of its own, or one shared with FMUs of the same checks
        row = rows.get(f"`{name}`") or next((v for k, v in rows.items() if f"`{name}`" in k.split(", ")), None)
        assert row == ", ".join(load(name)["behaviour"]), name


@pytest.mark.e2e  # 4 s
def test_check_against_reference_results_written_by_vga_fmu_reference(fmu_paths, tmp_path):
    """`vga-fmu reference` then `vga-fmu check --reference`: the same FMU passes each output's
    comparison; a reference with one output shifted fails naming that output."""
    ref = tmp_path / "ref"
    p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", "reference", str(fmu_paths["Skyhook"]), "-o", str(ref)],
                       cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0, p.stdout
    rc, out = vga_fmu_check([fmu_paths["Skyhook"], "--quick", "--reference", ref], cwd=tmp_path)
    assert rc == 0, out
    assert "PASS   reference.F_ref" in out
    csv = ref / "Skyhook_ref.csv"
    lines = csv.read_text().splitlines()
    head = lines[0].split(",")
    k = head.index("F_ref") if "F_ref" in head else head.index('"F_ref"')
    rows = [line.split(",") for line in lines[1:]]
    for r in rows:
        r[k] = repr(float(r[k]) + 50.0)
    csv.write_text("\n".join([lines[0]] + [",".join(r) for r in rows]) + "\n")
    rc, out = vga_fmu_check([fmu_paths["Skyhook"], "--quick", "--reference", ref], cwd=tmp_path)
    assert rc == 1, out
    assert any(line.startswith("FAIL") and "reference.F_ref" in line for line in out.splitlines()), out
