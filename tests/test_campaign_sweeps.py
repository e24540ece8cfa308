"""The sweep campaign: damaged cache entries and a second sweep into the same ``--out``, through the CLI.

Each case runs ``vga-fmu sweep`` on a folder of its own (a cache case through ``vga_fmu.cli.main(argv)``
in this process, a folder case in fresh interpreters: two at the same time is its point):

* a **cache** case copies the folder of a finished sweep, damages one cache entry
  (valid JSON that is not an object, metrics that are strings, NaN, missing, ...)
  and runs the same sweep again;
* a **folder** case runs a second, different sweep into the first one's ``--out``,
  after it or at the same time.

A case is

* ``clear``: cache: exit 0, the table equal to that of an undamaged run and one note on stderr naming
  the damaged entry; folder: the second sweep refused (exit 2) with a message naming ``--out`` and the
  first sweep, the first sweep's table and marker intact (at the same time: one of the two runs, the
  other is refused);
* ``unclear``: the right table but no note, or refused where it could have recomputed;
* ``silent``: exit 0 with a wrong table (a damaged value used) or a folder holding one sweep's table and
  the other's marker;
* ``crash``: a Python traceback, or killed; ``hang``: not done within the time limit.

The test asserts that every case is clear and prints the counts.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from inprocess import run_cli

TIME_LIMIT = 120
KIN = "vga_fmu.sweep:kinematics_point"
SWEEP_A = {"name": "sweep_a", "point": KIN, "grid": {"alpha_deg": [0.0, 15.0], "gamma_deg": [-30.0, 0.0, 30.0]},
           "metrics": ["F_act_N", "M_d_Nm", "c_eff_N_per_mm"]}
SWEEP_B = {"name": "sweep_b", "point": KIN, "grid": {"gamma_deg": [-60.0, 60.0]}, "metrics": ["F_act_N"]}
SLOW_POINT = textwrap.dedent("""
    import time

    def run(values, scenario):
        time.sleep(values.get("sleep", 0.0))
        return {"square": values["x"] ** 2}
""")
SLOW_A = {"name": "slow_a", "point": "vga_campaign_slow:run", "fixed": {"sleep": 0.3},
          "grid": {"x": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]}, "metrics": ["square"]}
SLOW_B = {"name": "slow_b", "point": "vga_campaign_slow:run", "fixed": {"sleep": 0.3},
          "grid": {"x": [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]}, "metrics": ["square"]}


def _set_metric(name, value):
    def damage(entry: dict) -> str:
        entry["metrics"][name] = value
        return json.dumps(entry)
    return damage


def _drop_metric(name):
    def damage(entry: dict) -> str:
        del entry["metrics"][name]
        return json.dumps(entry)
    return damage


def _set(key, value):
    def damage(entry: dict) -> str:
        entry[key] = value
        return json.dumps(entry)
    return damage


def _text(text):
    return lambda entry: text


#: (id, how the entry is damaged: entry dict -> new file text)
CACHE_CASES = [
    ("cache-list", _text("[1, 2, 3]")),
    ("cache-string", _text('"a string"')),
    ("cache-number", _text("42")),
    ("cache-null", _text("null")),
    ("cache-not-json", _text("{not json")),
    ("cache-empty", _text("")),
    ("cache-binary", _text("\x00\x01\x02")),
    ("cache-metrics-list", _set("metrics", [1.0, 2.0, 3.0])),
    ("cache-metrics-string", _set("metrics", "F_act_N=1")),
    ("cache-metric-string", _set_metric("F_act_N", "12.5")),
    ("cache-metric-word", _set_metric("M_d_Nm", "oops")),
    ("cache-metric-nan", lambda e: json.dumps({**e, "metrics": {**e["metrics"], "F_act_N": float("nan")}})),
    ("cache-metric-inf", lambda e: json.dumps({**e, "metrics": {**e["metrics"], "M_d_Nm": float("inf")}})),
    ("cache-metric-overflow", lambda e: json.dumps(e).replace(str(e["metrics"]["F_act_N"]), "1e400")),
    ("cache-metric-null", _set_metric("F_act_N", None)),
    ("cache-metric-bool", _set_metric("F_act_N", True)),
    ("cache-metric-object", _set_metric("c_eff_N_per_mm", {"value": 1.0})),
    ("cache-metric-list", _set_metric("c_eff_N_per_mm", [1.0])),
    ("cache-metric-missing", _drop_metric("M_d_Nm")),
    ("cache-metrics-empty", _set("metrics", {})),
    ("cache-key-other", _set("key", "0" * 24)),
    ("cache-values-other", _set("values", {"alpha_deg": 99.0, "gamma_deg": 0.0})),
]
#: (id, first sweep, second sweep, at the same time)
FOLDER_CASES = [
    ("out-second-sweep-after", SWEEP_A, SWEEP_B, False),
    ("out-second-sweep-after-reverse", SWEEP_B, SWEEP_A, False),
    ("out-second-sweep-same-time", SLOW_A, SLOW_B, True),
]


def _env(mods: Path) -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in [str(mods), os.environ.get("PYTHONPATH")] if p))


def _cli(spec: Path, out: Path, env, cwd: Path):
    cmd = [sys.executable, "-m", "vga_fmu.cli", "sweep", str(spec), "--out", str(out), "--workers", "1",
           "--allow-import"]
    return subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            errors="replace")


def _wait(proc):
    try:
        _, err = proc.communicate(timeout=TIME_LIMIT)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return None, ""
    return proc.returncode, err


def _crashed(rc, err) -> bool:
    return "Traceback" in err or rc < 0 or rc not in (0, 1, 2)


def _write(path: Path, doc: dict) -> Path:
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def run_cache_case(case, root: Path, reference: Path, env) -> dict:
    cid, damage = case
    folder = root / cid
    shutil.copytree(reference, folder)
    out = folder / "out"
    victim = sorted((out / "cache").glob("*.json"))[1]
    victim.write_text(damage(json.loads(victim.read_text())))
    rc, err = run_cli(["sweep", folder / "a.yaml", "--out", out, "--workers", "1", "--allow-import"], folder)
    r = {"id": cid, "stderr": err}
    if rc is None:
        r["outcome"] = "hang"
    elif _crashed(rc, err):
        r["outcome"] = "crash"
    elif rc != 0:
        r["outcome"] = "unclear"
    elif (out / "sweep.csv").read_bytes() != (reference / "out" / "sweep.csv").read_bytes():
        r["outcome"] = "silent"
    else:
        notes = [ln for ln in err.splitlines() if victim.name in ln]
        r["outcome"] = "clear" if len(notes) == 1 else "unclear"
    return r


def run_folder_case(case, root: Path, env) -> dict:
    cid, first, second, same_time = case
    folder = root / cid
    folder.mkdir()
    a, b = _write(folder / "a.yaml", first), _write(folder / "b.yaml", second)
    out = folder / "out"
    r = {"id": cid, "stderr": ""}
    if same_time:
        pa, pb = _cli(a, out, env, folder), _cli(b, out, env, folder)
        (rca, erra), (rcb, errb) = _wait(pa), _wait(pb)
    else:
        rca, erra = _wait(_cli(a, out, env, folder))
        before = (out / "sweep.csv").read_bytes() if (out / "sweep.csv").exists() else None
        rcb, errb = _wait(_cli(b, out, env, folder))
    r["stderr"] = f"A: {erra}\nB: {errb}"
    if rca is None or rcb is None:
        r["outcome"] = "hang"
        return r
    if _crashed(rca, erra) or _crashed(rcb, errb):
        r["outcome"] = "crash"
        return r
    marker = json.loads((out / ".vga-fmu-sweep.json").read_text()) if (out / ".vga-fmu-sweep.json").exists() else {}
    table = (out / "sweep.csv").read_text() if (out / "sweep.csv").exists() else ""
    ran = [(d, e) for d, rc, e in ((first, rca, erra), (second, rcb, errb)) if rc == 0]
    refused = [(d, e) for d, rc, e in ((first, rca, erra), (second, rcb, errb)) if rc == 2]
    if len(ran) == 1 and len(refused) == 1:
        winner, msg = ran[0][0], refused[0][1]
        lines = table.splitlines()
        good = (marker.get("sweep") == winner["name"] and "--out" in msg and winner["name"] in msg
                and bool(lines) and lines[0].endswith(winner["metrics"][-1]) and len(lines) == 1 + _n_points(winner))
        if not same_time:
            good = good and winner is first and (out / "sweep.csv").read_bytes() == before
        r["outcome"] = "clear" if good else "unclear"
    elif len(ran) == 2:
        r["outcome"] = "silent"
    else:
        r["outcome"] = "unclear"
    return r


def _n_points(doc) -> int:
    n = 1
    for vals in doc["grid"].values():
        n *= len(vals)
    return n


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep_campaign")
    mods = root / "mods"
    mods.mkdir()
    (mods / "vga_campaign_slow.py").write_text(SLOW_POINT)
    env = _env(mods)
    reference = root / "reference"
    reference.mkdir()
    _write(reference / "a.yaml", SWEEP_A)
    rc, err = _wait(_cli(reference / "a.yaml", reference / "out", env, reference))
    assert rc == 0, err
    with ThreadPoolExecutor(max_workers=2) as pool:
        folders = pool.map(lambda c: run_folder_case(c, root, env), FOLDER_CASES)
        results = [run_cache_case(c, root, reference, env) for c in CACHE_CASES]  # meanwhile, one at a time
        results += list(folders)
    counts = {k: sum(r["outcome"] == k for r in results) for k in ("clear", "unclear", "silent", "crash", "hang")}
    print(f"\nsweep campaign: tried {len(results)} / " + " / ".join(f"{k} {v}" for k, v in counts.items()))
    for r in results:
        print(f"  {r['id']}: {r['outcome']}")
    return {r["id"]: r for r in results}, counts


def test_campaign_counts(campaign):
    results, _ = campaign
    bad = {i: (r["outcome"], r["stderr"][-800:]) for i, r in results.items() if r["outcome"] != "clear"}
    assert not bad, bad


@pytest.mark.parametrize("cid", [c[0] for c in CACHE_CASES] + [c[0] for c in FOLDER_CASES])
def test_case(campaign, cid):
    r = campaign[0][cid]
    assert r["outcome"] == "clear", r
