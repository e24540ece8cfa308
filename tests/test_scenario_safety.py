"""Issue 9, items 6-8 and the shape of the scenario reader: which file a message names, relative
paths, safe YAML (encodings, depth, aliases, tags, duplicate keys), limits checked before anything runs."""

import ast
import shutil
import time
from pathlib import Path

import pytest
import yaml

from vga_fmu import sweep as S
from vga_fmu.cosim import ScenarioError, load_scenario
from vga_fmu.cosim import yamlread
from vga_fmu.cosim.clitools import parse_sets as _parse_sets
from vga_fmu.cosim.scenario import WIRING_DIR

ROOT = Path(__file__).resolve().parent.parent

BASE = {
    "name": "t",
    "wiring": "actuator",
    "inputs": {"kinematics.alpha": 0.0, "force.F_ref": 3433.5},
    "simulation": {"stop_time": 0.01, "step": 1.0e-4},
    "record": {"variables": ["force.F_ref", "kinematics.F_act"]},
}


def write(folder: Path, doc, name="s.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / name
    if isinstance(doc, bytes):
        p.write_bytes(doc)
    else:
        p.write_text(doc if isinstance(doc, str) else yaml.safe_dump(doc, sort_keys=False))
    return p


def problems(path, **kw) -> list:
    with pytest.raises(ScenarioError) as e:
        load_scenario(path, **kw)
    return e.value.problems


def with_components(**comps):
    return {**BASE, "components": comps}


# --- item 6: the user's file is named, relative paths are relative to the file naming them

@pytest.mark.parametrize("comps, key, text", [
    ({"drive": {"fmu": "VgaDrvie"}}, "components.drive.fmu", "unknown FMU 'VgaDrvie'"),
    ({"kinematics": {"parameters": {"m_l": "heavy"}}}, "components.kinematics.parameters.m_l",
     "must be a finite number, got 'heavy'"),
    ({"force": {"step_multiple": 2.5}}, "components.force.step_multiple", "whole number >= 1, got 2.5"),
    ({"drive": {"fmu": "sub/Missing.fmu"}}, "components.drive.fmu", "no FMU file at"),
])
def test_problems_of_builtin_wiring_components_name_the_scenario(tmp_path, comps, key, text):
    p = write(tmp_path, with_components(**comps))
    probs = problems(p)
    assert len(probs) == 1, probs
    assert probs[0].startswith(f"{p}: {key}: ") and text in probs[0], probs
    assert str(WIRING_DIR) not in probs[0].split(":")[0]


def test_a_missing_fmu_is_looked_for_beside_the_scenario(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    p = write(tmp_path / "scen", with_components(drive={"fmu": "sub/Missing.fmu"}))
    assert f"no FMU file at {tmp_path / 'scen' / 'sub' / 'Missing.fmu'}" in problems(p)[0]


def test_a_file_that_is_not_a_zip_is_named_with_the_scenario(tmp_path):
    p = write(tmp_path, with_components(drive={"fmu": "Fake.fmu"}))
    (tmp_path / "Fake.fmu").write_text("not a zip")
    probs = problems(p)
    assert len(probs) == 1 and probs[0].startswith(f"{p}: components.drive.fmu: {tmp_path / 'Fake.fmu'}: not an FMU "
                                                   "(not a zip archive"), probs


def test_override_of_a_builtin_wiring_component_names_the_scenario(tmp_path):
    p = write(tmp_path, BASE)
    probs = problems(p, overrides={"drive.frction": False})
    assert probs == [f"{p}: components.drive.parameters.frction: VgaDrive has no variable 'frction' "
                     "(did you mean 'friction'?) (value set by override 'drive.frction')"]


def test_relative_fmu_paths_are_relative_to_the_file_naming_them(tmp_path, monkeypatch, fmu_paths):
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    # named in the scenario (over a built-in wiring): beside the scenario
    scen = tmp_path / "scen"
    scen.mkdir()
    shutil.copy(fmu_paths["VgaDrive"], scen / "MyDrive.fmu")
    sc = load_scenario(write(scen, with_components(drive={"fmu": "MyDrive.fmu"})))
    assert sc.components["drive"].model == str(scen / "MyDrive.fmu")
    # named in a wiring file of the user's: beside that wiring
    wdir = tmp_path / "wirings"
    wdir.mkdir()
    shutil.copy(fmu_paths["VgaKinematics"], wdir / "K.fmu")
    wiring = yaml.safe_load((WIRING_DIR / "actuator.yaml").read_text())
    wiring["components"]["kinematics"]["fmu"] = "K.fmu"
    write(wdir, wiring, "w.yaml")
    sc = load_scenario(write(scen, {**BASE, "wiring": "../wirings/w.yaml"}, "t.yaml"))
    assert sc.components["kinematics"].model == str(wdir / "K.fmu")


def test_a_problem_of_a_users_wiring_names_that_wiring(tmp_path):
    wiring = yaml.safe_load((WIRING_DIR / "actuator.yaml").read_text())
    wiring["components"]["drive"]["parameters"] = {"R": "low"}
    w = write(tmp_path, wiring, "w.yaml")
    probs = problems(write(tmp_path, {**BASE, "wiring": "w.yaml"}))
    assert len(probs) == 1 and probs[0].startswith(f"{w}: components.drive.parameters.R: "), probs


# --- item 7: one message, no traceback, nothing expanded, before anything runs

def test_binary_and_latin1_files_are_refused_with_the_offset(tmp_path):
    p = write(tmp_path, "name: caf\xe9\n".encode("latin-1"))
    assert problems(p) == [f"{p}: (document): not UTF-8 text (byte 0xe9 at offset 9): a YAML file must be UTF-8 text"]
    p = write(tmp_path, b"\x00\x01\x02 binary")
    assert "a binary file, not YAML text" in problems(p)[0]


def test_deep_nesting_is_refused_not_a_recursion_error(tmp_path):
    p = write(tmp_path, "name: t\nsimulation: " + "[" * 5000 + "]" * 5000 + "\n")
    probs = problems(p)
    assert len(probs) == 1 and f"nested deeper than {yamlread.MAX_DEPTH} levels" in probs[0]


def _bomb(levels=9, width=9):
    items = [f"&l0 [{', '.join(['lol'] * width)}]"]
    items += [f"&l{i} [{', '.join([f'*l{i - 1}'] * width)}]" for i in range(1, levels)]
    return "[" + ", ".join(items) + "]"


@pytest.mark.parametrize("where", ["name", "simulation.stop_time"])
def test_an_anchor_bomb_is_refused_quickly_and_not_expanded(tmp_path, where):
    text = yaml.safe_dump(BASE, sort_keys=False)
    text = text.replace("name: t", f"name: {_bomb()}") if where == "name" else \
        text.replace("stop_time: 0.01", f"stop_time: {_bomb()}")
    t0 = time.perf_counter()
    probs = problems(write(tmp_path, text))
    assert time.perf_counter() - t0 < 5
    assert len(probs) == 1 and "expands to more than" in probs[0] and f": {where}[" in probs[0], probs
    assert len(probs[0]) < 400


def test_messages_show_large_values_shortened():
    assert len(yamlread.short(list(range(10 ** 6)))) < 100
    shared = ["lol"] * 9
    for _ in range(8):
        shared = [shared] * 9  # 9**9 strings if expanded
    assert len(yamlread.short(shared)) < 400


def test_python_tags_are_refused_and_not_run(tmp_path):
    p = write(tmp_path, f"name: !!python/object/apply:os.system ['touch {tmp_path / 'pwned'}']\n")
    probs = problems(p)
    assert len(probs) == 1 and "tags such as !!python/... are refused" in probs[0]
    assert not (tmp_path / "pwned").exists()


def test_set_values_that_cannot_be_read_name_the_scenario_and_key(tmp_path):
    with pytest.raises(ScenarioError) as e:
        _parse_sets(["drive.friction=[1,", f"drive.R=!!python/object/apply:os.system ['touch {tmp_path}/x']",
                     "nothing"], "s.yaml")
    probs = e.value.problems
    assert len(probs) == 3
    assert probs[0].startswith("s.yaml: --set drive.friction: cannot read the value '[1,': YAML syntax error")
    assert probs[1].startswith("s.yaml: --set drive.R: ") and "refused" in probs[1]
    assert probs[2].startswith("s.yaml: --set 'nothing': --set takes KEY=VALUE")
    assert not (tmp_path / "x").exists()
    assert _parse_sets(["drive.friction=false", "simulation.stop_time=0.4"]) == {
        "drive.friction": False, "simulation.stop_time": 0.4}


@pytest.mark.parametrize("sim, needle", [
    ({"stop_time": 1.0e9}, "= 1e+13 communication steps: more than the 1e+09"),
    ({"step": 1.0e-300}, "communication steps: more than the 1e+09"),
])
def test_runs_that_would_never_end_are_refused(tmp_path, sim, needle):
    p = write(tmp_path, {**BASE, "simulation": {**BASE["simulation"], **sim}})
    probs = problems(p)
    assert len(probs) == 1 and probs[0].startswith(f"{p}: simulation: ") and needle in probs[0], probs
    assert "72.8 TiB" in probs[0] or "EiB" in probs[0]


def test_runs_that_would_not_fit_in_memory_are_refused_with_the_number(tmp_path, monkeypatch):
    monkeypatch.setenv("VGA_FMU_MEMORY_LIMIT", str(10 * 1024 ** 2))  # 10 MiB
    p = write(tmp_path, {**BASE, "simulation": {"stop_time": 100.0, "step": 1.0e-4}})
    probs = problems(p)
    assert len(probs) == 1 and probs[0].startswith(f"{p}: simulation: stop_time 100 s / step 0.0001 s = 1e+06 steps "
                                                   "needs about 145.0 MiB of memory"), probs
    assert "more than the 10.0 MiB a run may use (VGA_FMU_MEMORY_LIMIT)" in probs[0]
    monkeypatch.delenv("VGA_FMU_MEMORY_LIMIT")
    load_scenario(p)  # fits this machine


def test_signal_values_beyond_the_limit_are_refused(tmp_path):
    p = write(tmp_path, {**BASE, "inputs": {"kinematics.alpha": 0.0, "force.F_ref": {
        "sine": {"amplitude": 1.0e308, "frequency": 10.0, "offset": 3433.5}}}})
    probs = problems(p)
    assert probs == [f"{p}: inputs.force.F_ref.sine.amplitude: 1e+308 is larger in magnitude than the 1e+15 a "
                     "signal value may be (limit 1e+15: beyond it the sampled signal, its metrics and plots overflow)"]


def test_a_table_file_that_is_not_text_is_refused(tmp_path):
    (tmp_path / "f.csv").write_bytes("time,F\xe9\n0,1\n1,2\n".encode("latin-1"))
    p = write(tmp_path, {**BASE, "inputs": {"kinematics.alpha": 0.0, "force.F_ref": {"table": {"file": "f.csv"}}}})
    probs = problems(p)
    assert len(probs) == 1 and probs[0].startswith(f"{p}: inputs.force.F_ref.table.file: ") and "not UTF-8" in probs[0]


# --- item 8: duplicate keys

def test_duplicate_keys_are_refused_in_scenarios(tmp_path):
    text = yaml.safe_dump(BASE, sort_keys=False).replace("stop_time: 0.01", "stop_time: 0.2\n  stop_time: 0.4")
    p = write(tmp_path, text)
    probs = problems(p)
    assert len(probs) == 1 and probs[0].startswith(f"{p}: simulation.stop_time: key 'stop_time' is given twice "
                                                   "(lines "), probs


def test_duplicate_keys_are_refused_in_wirings(tmp_path):
    wiring = (WIRING_DIR / "actuator.yaml").read_text()
    w = write(tmp_path, wiring + "\ndescription: again\n", "w.yaml")
    probs = problems(write(tmp_path, {**BASE, "wiring": "w.yaml"}))
    assert len(probs) == 1 and probs[0].startswith(f"{w}: description: key 'description' is given twice"), probs


def test_duplicate_keys_are_refused_in_sweeps(tmp_path):
    p = tmp_path / "sw.yaml"
    p.write_text("point: vga_fmu.sweep:kinematics_point\ngrid:\n  gamma_deg: [0.0]\n  gamma_deg: [1.0]\n")
    with pytest.raises(S.SweepError) as e:
        S.load(p)
    assert e.value.problems[0].startswith(f"{p}: grid.gamma_deg: key 'gamma_deg' is given twice")


def test_merge_keys_still_override():
    assert yamlread.loads("a: &a {x: 1, y: 2}\nb: {<<: *a, x: 3}\n")["b"] == {"x": 3, "y": 2}


# --- shape: one job per module, none much over 400 lines; the old API still importable

def test_scenario_modules_stay_small():
    cosim = ROOT / "src" / "vga_fmu" / "cosim"
    for name in ("scenario", "yamlread", "problems", "wirings", "components", "sections", "overrides", "spec",
                 "outdir"):
        n = len((cosim / f"{name}.py").read_text().splitlines())
        assert n <= 450, (name, n)  # "none much over 400"


def test_the_public_names_scenario_offered_are_still_importable():
    old = ("ALGORITHMS BACKENDS METRICS METRIC_OPTIONS SECTIONS WIRING_SECTIONS WIRING_DIR ProblemsError "
           "ScenarioError Component Connection Event Metric Plot Scenario load_scenario apply_overrides "
           "resolve_wiring builtin_wirings Signal as_number parse_signal").split()
    import vga_fmu.cosim.scenario as sc

    assert [n for n in old if not hasattr(sc, n)] == []
    from vga_fmu.cosim import CosimError, RunResult, Scenario, ScenarioError, load_scenario, run_scenario  # noqa


def test_divide_by_is_a_whitelisted_expression_not_eval(tmp_path):
    src = (ROOT / "src" / "vga_fmu" / "cosim" / "sections.py").read_text()
    calls = {n.func.id for n in ast.walk(ast.parse(src)) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    assert not calls & {"eval", "exec", "compile"}
    p = write(tmp_path, {**BASE, "summary": {"m": {"rms": "kinematics.F_act",
                                                   "divide_by": f"__import__('os').system('touch {tmp_path}/x')"}}})
    assert "only numbers, component.parameter" in problems(p)[0]
    assert not (tmp_path / "x").exists()


# --- the same reader and rules for sweep files

@pytest.mark.parametrize("text, key", [
    (bytes(range(256)), "(document)"),
    ("name: caf\xe9\n".encode("latin-1"), "(document)"),
    ("grid: " + "[" * 5000 + "]" * 5000, "(document)"),
    (f"point: vga_fmu.sweep:kinematics_point\ngrid: {{a: {_bomb()}}}\n", "grid.a"),
    ("name: ../../../escaped\npoint: vga_fmu.sweep:kinematics_point\ngrid: {gamma_deg: [0.0]}\n", "name"),
    ("name: /tmp/escaped\npoint: vga_fmu.sweep:kinematics_point\ngrid: {gamma_deg: [0.0]}\n", "name"),
    ("point: !!python/name:os.system\ngrid: {gamma_deg: [0.0]}\n", "(document)"),
    ("point: vga_fmu.sweep:kinematics_point\ngrid: {gamma_deg: [0.0]}\nplot: {x: [1]}\n", "plot.x"),
])
def test_malformed_sweep_files_give_one_message_naming_file_and_key(tmp_path, text, key):
    p = tmp_path / "sw.yaml"
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(S.SweepError) as e:
        S.load(p)
    assert len(e.value.problems) == 1 and e.value.problems[0].startswith(f"{p}: {key}"), e.value.problems


def test_a_sweep_plot_that_cannot_scale_its_axes_keeps_the_table(tmp_path, capsys):
    sw = S.from_dict({"point": "vga_fmu.sweep:kinematics_point", "grid": {"gamma_deg": [1.0e308]}})
    res = S.run(sw, tmp_path / "out", workers=1, progress=False)
    assert res.table.is_file() and res.plot is None
    assert "sweep.png not written" in capsys.readouterr().err
