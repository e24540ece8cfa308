"""The malformed-scenario campaign of issue 9, as a test: every case through the real command line.

Each case is a scenario (and sometimes a wiring, a table, an FMU-named file, ``--set`` values or an
``--out`` folder) written into a folder of its own beside some files of "the user's" (a photo, a
folder of photos, notes); ``vga-fmu validate`` or ``vga-fmu run`` is then run on it in a fresh
interpreter with a time limit and a memory limit where exhausting them is the point (:data:`FRESH`),
in this process through ``vga_fmu.cli.main(argv)`` otherwise (the same command, its exit status and
its stderr; an exception escaping ``main`` is a crash). A case is

* ``clear``: refused (exit 1 or 2) with messages that each name the user's file and the key;
* ``unclear``: refused, but a message misses the file or the key;
* ``silent``: accepted (exit 0) although malformed;
* ``crash``: a Python traceback, or killed;
* ``hang``: not done within the time limit;
* ``lost``: a file of the user's changed or gone (counted besides the above).

The test asserts that every case is clear and nothing is lost, and prints the counts.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from inprocess import run_cli

#: seconds a case may take (a validation is well under one)
TIME_LIMIT = 60
#: bytes of address space a case may use (a case trying to build terabytes fails fast instead)
MEMORY_LIMIT = 4 * 1024 ** 3

BASE = {
    "name": "t",
    "wiring": "actuator",
    "inputs": {"kinematics.alpha": 0.0, "force.F_ref": {"sine": {"offset": 3433.5, "amplitude": 200.0,
                                                                 "frequency": 10.0}}},
    "simulation": {"stop_time": 0.01, "step": 1.0e-4},
    "record": {"variables": ["force.F_ref", "kinematics.F_act"]},
    "summary": {"rms": {"rms": ["kinematics.F_act", "force.F_ref"]}},
    "plots": [{"file": "f.png", "y": ["kinematics.F_act", "force.F_ref"]}],
}

USER_FILES = {"holiday.png": b"\x89PNG my holiday", "notes.txt": b"my notes", "photos.png/beach.png": b"sand"}


def _dump(doc) -> str:
    return yaml.safe_dump(doc, sort_keys=False)


def _with(**changes) -> str:
    """The base scenario with top-level sections replaced (``None`` deletes)."""
    doc = {k: v for k, v in BASE.items()}
    for k, v in changes.items():
        if v is None:
            doc.pop(k, None)
        else:
            doc[k] = v
    return _dump(doc)


def _sim(**kw) -> str:
    return _with(simulation={**BASE["simulation"], **kw})


def _base_text() -> str:
    return _dump(BASE)


def _bomb(levels: int = 9, width: int = 9) -> str:
    """A flow sequence whose anchors double up: 9**9 strings once expanded (billion laughs)."""
    items = [f"&l0 [{', '.join(['lol'] * width)}]"]
    for i in range(1, levels):
        items.append(f"&l{i} [{', '.join([f'*l{i - 1}'] * width)}]")
    return "[" + ", ".join(items) + "]"


def _component(name: str, **spec) -> str:
    return _with(components={name: spec})


def _events(events) -> str:
    return _with(events=events)


def _summary(**metric) -> str:
    return _with(summary={"m": {"rms": "kinematics.F_act", **metric}})


#: (id, command, scenario text or bytes, extra files {name: text/bytes}, extra argv, file named, key named)
CASES = [
    # -- reading
    ("binary", "validate", bytes(range(256)) * 4, {}, [], "s.yaml", "(document)"),
    ("latin-1", "validate", "name: caf\xe9\n".encode("latin-1") + _base_text().encode(), {}, [], "s.yaml",
     "(document)"),
    ("utf-16", "validate", _base_text().encode("utf-16"), {}, [], "s.yaml", "(document)"),
    ("nested-5000-lists", "validate", "name: t\nsimulation: " + "[" * 5000 + "]" * 5000 + "\n", {}, [],
     "s.yaml", "(document)"),
    ("nested-5000-maps", "validate", "name: t\nsimulation: " + "{a: " * 5000 + "1" + "}" * 5000 + "\n", {}, [],
     "s.yaml", "(document)"),
    ("anchor-bomb-as-value", "validate", _base_text().replace("stop_time: 0.01", f"stop_time: {_bomb()}"), {},
     [], "s.yaml", "simulation.stop_time"),
    ("anchor-bomb-as-name", "validate", _base_text().replace("name: t", f"name: {_bomb()}"), {}, [],
     "s.yaml", "name"),
    ("anchor-bomb-as-key", "validate", _base_text() + f"? {_bomb()}\n: 1\n", {}, [], "s.yaml", "(key)"),
    ("recursive-alias", "validate", _base_text().replace("name: t", "name: &r [1, *r]"), {}, [], "s.yaml",
     "name"),
    ("yaml-syntax", "validate", "name: t\ncomponents: [a, b\n", {}, [], "s.yaml", "(document)"),
    ("yaml-tab-indent", "validate", "name: t\nsimulation:\n\tstop_time: 1\n", {}, [], "s.yaml", "(document)"),
    ("python-tag-in-file", "validate", "name: !!python/object/apply:os.system ['touch pwned']\n", {}, [],
     "s.yaml", "(document)"),
    ("top-level-list", "validate", "- a\n- b\n", {}, [], "s.yaml", "(document)"),
    ("empty-file", "validate", "", {}, [], "s.yaml", "(document)"),
    ("duplicate-key", "validate", _base_text().replace("stop_time: 0.01", "stop_time: 0.01\n  stop_time: 0.02"),
     {}, [], "s.yaml", "simulation.stop_time"),
    ("duplicate-section", "validate", _base_text() + "name: u\n", {}, [], "s.yaml", "name"),
    ("duplicate-input", "validate", _base_text().replace("  kinematics.alpha: 0.0",
                                                         "  kinematics.alpha: 0.0\n  kinematics.alpha: 1.0"),
     {}, [], "s.yaml", "inputs.kinematics.alpha"),
    ("duplicate-key-in-wiring", "validate", _with(wiring="w.yaml"),
     {"w.yaml": "components:\n  a: {fmu: VgaKinematics}\n  a: {fmu: VgaDrive}\n"}, [], "w.yaml", "components.a"),
    ("bomb-in-wiring", "validate", _with(wiring="w.yaml"), {"w.yaml": f"description: {_bomb()}\n"}, [],
     "w.yaml", "description"),
    ("binary-wiring", "validate", _with(wiring="w.yaml"), {"w.yaml": bytes(range(256))}, [], "w.yaml",
     "(document)"),
    ("missing-wiring", "validate", _with(wiring="nowhere/w.yaml"), {}, [], "s.yaml", "wiring"),
    # -- --set
    ("set-malformed", "validate", _base_text(), {}, ["--set", "drive.friction=[1,"], "s.yaml", "drive.friction"),
    ("set-python-tag", "validate", _base_text(), {},
     ["--set", "drive.friction=!!python/object/apply:os.system ['touch pwned']"], "s.yaml", "drive.friction"),
    ("set-no-equals", "validate", _base_text(), {}, ["--set", "drive.friction"], "s.yaml", "--set"),
    ("set-misspelt-parameter", "validate", _base_text(), {}, ["--set", "drive.frction=false"], "s.yaml",
     "components.drive.parameters.frction"),
    ("set-unknown-component", "validate", _base_text(), {}, ["--set", "driv.friction=false"], "s.yaml",
     "driv.friction"),
    ("set-huge-stop-time", "validate", _base_text(), {}, ["--set", "simulation.stop_time=1.0e9"], "s.yaml",
     "stop_time"),
    ("set-bomb", "validate", _base_text(), {}, ["--set", f"drive.R={_bomb()}"], "s.yaml", "drive.R"),
    # -- components from the built-in wiring (the scenario's file is named, not the wiring's)
    ("wiring-fmu-misspelt", "validate", _component("drive", fmu="VgaDrvie"), {}, [], "s.yaml",
     "components.drive.fmu"),
    ("wiring-parameter-text", "validate", _component("kinematics", parameters={"m_l": "heavy"}), {}, [],
     "s.yaml", "components.kinematics.parameters.m_l"),
    ("wiring-step-multiple-fraction", "validate", _component("force", step_multiple=2.5), {}, [], "s.yaml",
     "components.force.step_multiple"),
    ("wiring-step-multiple-huge", "validate", _component("force", step_multiple=10 ** 30), {}, [], "s.yaml",
     "components.force.step_multiple"),
    ("wiring-fmu-missing", "validate", _component("drive", fmu="sub/Missing.fmu"), {}, [], "s.yaml",
     "components.drive.fmu"),
    ("wiring-fmu-not-zip", "validate", _component("drive", fmu="Fake.fmu"), {"Fake.fmu": "not a zip"}, [],
     "s.yaml", "components.drive.fmu"),
    ("wiring-fmu-binary", "validate", _component("drive", fmu="Fake.fmu"), {"Fake.fmu": bytes(range(256))}, [],
     "s.yaml", "components.drive.fmu"),
    ("component-list", "validate", _with(components="drive"), {}, [], "s.yaml", "components"),
    ("connections-mapping", "validate", _with(connections={"a": 1}), {}, [], "s.yaml", "connections"),
    # -- numbers and limits
    ("stop-time-1e9", "validate", _sim(stop_time=1.0e9), {}, [], "s.yaml", "stop_time"),
    ("stop-time-1e400", "validate", _sim(stop_time="1e400"), {}, [], "s.yaml", "simulation.stop_time"),
    ("stop-time-nan", "validate", _sim(stop_time=float("nan")), {}, [], "s.yaml", "simulation.stop_time"),
    ("stop-time-inf", "validate", _sim(stop_time=float("inf")), {}, [], "s.yaml", "simulation.stop_time"),
    ("stop-time-negative", "validate", _sim(stop_time=-1.0), {}, [], "s.yaml", "simulation.stop_time"),
    ("step-1e-300", "validate", _sim(step=1.0e-300), {}, [], "s.yaml", "step"),
    ("step-zero", "validate", _sim(step=0.0), {}, [], "s.yaml", "simulation.step"),
    ("step-text", "validate", _sim(step="fast"), {}, [], "s.yaml", "simulation.step"),
    ("algorithm-list", "validate", _sim(algorithm=["jacobi"]), {}, [], "s.yaml", "simulation.algorithm"),
    ("record-interval-tiny", "validate", _with(record={"interval": 1.0e-300}), {}, [], "s.yaml",
     "record.interval"),
    ("record-variables-text", "validate", _with(record={"variables": "all"}), {}, [], "s.yaml",
     "record.variables"),
    ("amplitude-1e308", "run", _with(inputs={"kinematics.alpha": 0.0, "force.F_ref": {
        "sine": {"offset": 3433.5, "amplitude": 1.0e308, "frequency": 10.0}}}), {}, [], "s.yaml",
     "inputs.force.F_ref.sine.amplitude"),
    ("constant-1e300", "validate", _with(inputs={"kinematics.alpha": 1.0e300, "force.F_ref": 3433.5}), {}, [],
     "s.yaml", "inputs.kinematics.alpha"),
    ("table-latin-1", "validate", _with(inputs={"kinematics.alpha": 0.0, "force.F_ref": {"table": {
        "file": "f.csv"}}}), {"f.csv": "time,F_r\xe9f\n0,1\n1,2\n".encode("latin-1")}, [], "s.yaml",
     "inputs.force.F_ref.table.file"),
    ("table-binary", "validate", _with(inputs={"kinematics.alpha": 0.0, "force.F_ref": {"table": {
        "file": "f.csv"}}}), {"f.csv": bytes(range(256))}, [], "s.yaml", "inputs.force.F_ref.table.file"),
    ("table-missing", "validate", _with(inputs={"kinematics.alpha": 0.0, "force.F_ref": {"table": {
        "file": "nowhere.csv"}}}), {}, [], "s.yaml", "inputs.force.F_ref.table.file"),
    ("road-class-list", "validate", _with(inputs={"kinematics.alpha": 0.0, "force.F_ref": {"iso8608": {
        "class": ["C"], "speed_kmh": 80, "length": 100}}}), {}, [], "s.yaml", "inputs.force.F_ref.iso8608.class"),
    ("event-time-huge", "validate", _events([{"time": 1.0e308, "set": {"drive.friction": False}}]), {}, [],
     "s.yaml", "events[0].time"),
    ("events-mapping", "validate", _events({"time": 0.0}), {}, [], "s.yaml", "events"),
    ("metric-from-inf", "validate", _summary(**{"from": float("inf")}), {}, [], "s.yaml", "summary.m.from"),
    ("divide-by-code", "validate", _summary(divide_by="__import__('os').system('touch pwned')"), {}, [],
     "s.yaml", "summary.m.divide_by"),
    ("divide-by-power", "validate", _summary(divide_by="9**9**9**9"), {}, [], "s.yaml", "summary.m.divide_by"),
    ("divide-by-zero", "validate", _summary(divide_by="1/0"), {}, [], "s.yaml", "summary.m.divide_by"),
    ("plot-file-up", "validate", _with(plots=[{"file": "../../x.png", "y": ["force.F_ref"]}]), {}, [],
     "s.yaml", "plots[0].file"),
    ("plot-file-absolute", "validate", _with(plots=[{"file": "/tmp/x.png", "y": ["force.F_ref"]}]), {}, [],
     "s.yaml", "plots[0].file"),
    # -- names and output folders
    ("name-dot", "run", _with(name="."), {}, [], "s.yaml", "name"),
    ("name-dotdot", "run", _with(name=".."), {}, [], "s.yaml", "name"),
    ("name-escape", "validate", _with(name="../escape"), {}, [], "s.yaml", "name"),
    ("name-absolute", "validate", _with(name="/tmp/escape"), {}, [], "s.yaml", "name"),
    ("name-number", "validate", _with(name=12345), {}, [], "s.yaml", "name"),
    ("out-with-user-files", "run", _base_text(), {}, ["--out", "."], "s.yaml", "--out"),
    ("out-with-user-folder", "run", _base_text(), {"res/photos.png/beach.png": b"sand"}, ["--out", "res"],
     "s.yaml", "--out"),
    ("out-with-user-file-inside", "run", _base_text(), {"res/holiday.png": b"sun", "res/results.csv": b"mine"},
     ["--out", "res"], "s.yaml", "--out"),
    ("out-is-a-file", "run", _base_text(), {}, ["--out", "notes.txt"], "s.yaml", "--out"),
    ("out-parent", "run", _base_text(), {}, ["--out", ".."], "s.yaml", "--out"),
    ("out-empty-dot", "run", _base_text(), {"empty/.keep": b""}, ["--out", "empty/."], "s.yaml", "--out"),
    ("out-unwritable", "run", _base_text(), {}, ["--out", "/proc/vga-fmu-x"], "s.yaml", "--out"),
]


def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def _files(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


#: the cases run in a fresh interpreter under TIME_LIMIT and MEMORY_LIMIT: where a regression would
#: exhaust memory, the stack or time (deep nesting, anchor bombs, huge runs), which in this process
#: would take the test run down with it
FRESH = {"nested-5000-lists", "nested-5000-maps", "anchor-bomb-as-value", "anchor-bomb-as-name",
         "anchor-bomb-as-key", "recursive-alias", "bomb-in-wiring", "set-bomb", "set-huge-stop-time",
         "wiring-step-multiple-huge", "stop-time-1e9", "stop-time-1e400", "step-1e-300", "record-interval-tiny",
         "amplitude-1e308", "constant-1e300", "event-time-huge", "metric-from-inf"}


def _prepare(case, root: Path):
    cid, command, text, extra, argv, named, key = case
    folder = root / cid
    folder.mkdir(parents=True)
    for name, data in USER_FILES.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)
    scenario = folder / "s.yaml"
    scenario.write_bytes(text if isinstance(text, bytes) else text.encode())
    for name, data in extra.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data if isinstance(data, bytes) else data.encode())
    argv = [command, "s.yaml"] + list(argv)
    if command == "run":
        argv += ["--backend", "direct", "--quiet"]
    env = {"TMPDIR": str(root), "VGA_FMU_MEMORY_LIMIT": str(MEMORY_LIMIT // 4)}
    return folder, argv, env


def _fresh(argv, folder: Path, env: dict):
    """(exit status, stderr) of the command in a fresh interpreter; None: not done within TIME_LIMIT."""
    try:
        proc = subprocess.run([sys.executable, "-m", "vga_fmu.cli", *argv], cwd=folder, env=dict(os.environ, **env),
                              capture_output=True, text=True, errors="replace", timeout=TIME_LIMIT,
                              preexec_fn=_limits)
    except subprocess.TimeoutExpired:
        return None, ""
    return proc.returncode, proc.stderr


def run_case(case, root: Path) -> dict:
    cid, named, key = case[0], case[5], case[6]
    folder, argv, env = _prepare(case, root)
    user = _files(folder)  # every file there is the user's: none may change or go
    out = {"id": cid, "outcome": None, "lost": False, "stderr": "", "fresh": cid in FRESH}
    rc, err = (_fresh if cid in FRESH else run_cli)(argv, folder, env)
    if rc is None:
        out["outcome"] = "hang"
    else:
        out["stderr"] = err
        problems = [ln.strip() for ln in err.splitlines()
                    if ln.strip() and not ln.startswith(tuple("0123456789")) and ln.strip() != "nothing written"]
        if "Traceback" in err or rc < 0 or rc not in (0, 1, 2):
            out["outcome"] = "crash"
        elif rc == 0:
            out["outcome"] = "silent"
        elif problems and all(named in p and key in p for p in problems):
            out["outcome"] = "clear"
        else:
            out["outcome"] = "unclear"
    now = _files(folder)
    out["lost"] = any(now.get(name) != data for name, data in user.items())
    out["pwned"] = (folder / "pwned").exists()
    return out


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("campaign")
    assert FRESH <= {c[0] for c in CASES}
    with ThreadPoolExecutor(max_workers=max(2, min(4, os.cpu_count() or 2))) as pool:
        fresh = pool.map(lambda c: run_case(c, root), [c for c in CASES if c[0] in FRESH])
        here = [run_case(c, root) for c in CASES if c[0] not in FRESH]  # meanwhile, one at a time
        by_id = {r["id"]: r for r in [*fresh, *here]}
    results = [by_id[c[0]] for c in CASES]
    counts = {k: sum(r["outcome"] == k for r in results) for k in ("clear", "unclear", "silent", "crash", "hang")}
    counts["lost"] = sum(r["lost"] for r in results)
    print(f"\ncampaign: tried {len(results)} / " + " / ".join(f"{k} {v}" for k, v in counts.items()))
    return {r["id"]: r for r in results}, counts


def test_campaign_counts(campaign):
    results, counts = campaign
    bad = {i: (r["outcome"], r["stderr"][-600:]) for i, r in results.items() if r["outcome"] != "clear"}
    assert not bad, bad
    assert counts["lost"] == 0, [i for i, r in results.items() if r["lost"]]
    assert not [i for i, r in results.items() if r["pwned"]]


@pytest.mark.parametrize("cid", [c[0] for c in CASES])
def test_case(campaign, cid):
    r = campaign[0][cid]
    assert r["outcome"] == "clear" and not r["lost"] and not r["pwned"], r
