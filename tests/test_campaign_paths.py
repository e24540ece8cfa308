"""Odd temporary folders: ``vga-fmu run`` through the FMUs with TMPDIR under names users have.

A user name with an accent puts one in TEMP on Windows; a ``%`` or a ``+`` in a folder name is rare
but legal. pythonfmu 0.7 FMUs crash their host (SIGSEGV in ``fmi2Instantiate``) when they are
extracted under such a folder (tools/upstream/tmpdir_uri/repro.py, docs/vehicle-integration.md,
"Temporary folders"). Each case runs the Fig. 11 scenario for 0.12 s through the fmu backend in a
fresh interpreter with TMPDIR set to a folder of that name (holding a file of the user's) and is

* ``clear``: the same results as with a plain TMPDIR, nothing left behind in TMPDIR; or refused
  (exit 1) with a message that says what to set TMPDIR to;
* ``silent``: exit 0 with other results, or an extraction folder left behind;
* ``crash``: a traceback or killed by a signal (the segfault);
* ``hang``: not done within the time limit;
* ``lost``: the user's file in TMPDIR changed or gone (counted besides the above).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TIME_LIMIT = 120
NAMES = ("tmp_plain", "tmp with space", "tmp_\u00e9", "tmp_%20x", "tmp_+x", "tmp_\u65e5\u672c", "tmp_#&;x",
         "tmp_\u00e9/nested_%41")
USER_FILE = ("notes.txt", b"my notes")


def _scenario(folder: Path) -> Path:
    """Fig. 11 without its expect: section (shortened to 0.12 s its whole-period expectations fail,
    which is not what this campaign probes)."""
    import yaml

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "fig11_short.yaml"
    if not path.exists():
        doc = yaml.safe_load((ROOT / "scenarios" / "fig11_force_tracking.yaml").read_text())
        doc.pop("expect", None)
        path.write_text(yaml.safe_dump(doc))
    return path


def _run(fmu_dir: Path, tmp: Path, out: Path) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "vga_fmu.cli", "run", str(_scenario(out.parent)),
           "--fmu-dir", str(fmu_dir), "--out", str(out), "--no-plots", "--quiet",
           "--set", "simulation.stop_time=0.12"]
    env = dict(os.environ, TMPDIR=str(tmp))
    return subprocess.run(cmd, cwd=str(tmp.parent), env=env, capture_output=True, text=True, errors="replace",
                          timeout=TIME_LIMIT)


def _results(out: Path) -> dict:
    """The recorded table and the metrics (summary.json also holds timings, which differ run to run)."""
    import json

    if not (out / "results.csv").is_file():
        return {}
    return {"results.csv": (out / "results.csv").read_bytes(),
            "metrics": json.loads((out / "summary.json").read_text()).get("metrics")}


def run_case(name: str, fmu_dir: Path, root: Path, reference: dict) -> dict:
    tmp = root / "cases" / name
    tmp.mkdir(parents=True)
    (tmp / USER_FILE[0]).write_bytes(USER_FILE[1])
    out = root / "out" / name.replace("/", "_")
    res = {"name": name, "outcome": None, "lost": False, "stderr": ""}
    try:
        p = _run(fmu_dir, tmp, out)
    except subprocess.TimeoutExpired:
        res["outcome"] = "hang"
    else:
        res["stderr"] = p.stderr[-800:]
        left = sorted(x.name for x in tmp.iterdir() if x.name != USER_FILE[0])
        if p.returncode < 0 or "Traceback" in p.stderr or p.returncode not in (0, 1, 2):
            res["outcome"] = "crash"
        elif p.returncode == 0:
            same = reference is None or _results(out) == reference
            res["outcome"] = "clear" if same and not left else "silent"
            res["left"] = left
        else:
            res["outcome"] = "clear" if "set TMPDIR" in p.stderr and "Traceback" not in p.stderr else "unclear"
    res["lost"] = (tmp / USER_FILE[0]).read_bytes() != USER_FILE[1] if (tmp / USER_FILE[0]).exists() else True
    return res


@pytest.fixture(scope="module")
def campaign(fmu_paths, tmp_path_factory):
    fmu_dir = Path(fmu_paths["VgaActuator"]).parent
    root = tmp_path_factory.mktemp("paths")
    ref_tmp = root / "reference_tmp"
    ref_tmp.mkdir()
    p = _run(fmu_dir, ref_tmp, root / "reference")
    assert p.returncode == 0, p.stderr[-2000:]
    reference = _results(root / "reference")
    assert reference, "the reference run wrote no result"
    results = [run_case(n, fmu_dir, root, reference) for n in NAMES]
    counts = {k: sum(r["outcome"] == k for r in results) for k in ("clear", "unclear", "silent", "crash", "hang")}
    counts["lost"] = sum(r["lost"] for r in results)
    print(f"\ntemp-path campaign: tried {len(results)} / " + " / ".join(f"{k} {v}" for k, v in counts.items()))
    return {r["name"]: r for r in results}


@pytest.mark.parametrize("name", NAMES)
def test_run_with_an_odd_temporary_folder(campaign, name):
    r = campaign[name]
    assert r["outcome"] == "clear" and not r["lost"], r


def test_loadable_path_is_what_pythonfmu_decodes():
    from vga_fmu.cosim.backends import loadable_path

    assert loadable_path("/tmp/plain-folder_1.x~")
    assert loadable_path("/tmp/with space")
    for bad in ("/tmp/caf\u00e9", "/tmp/a%20b", "/tmp/a+b", "/tmp/a#b", "/tmp/\u65e5"):
        assert not loadable_path(bad), bad


def test_no_loadable_folder_is_refused_naming_tmpdir(monkeypatch, tmp_path):
    from vga_fmu.cosim import backends

    odd = tmp_path / "caf\u00e9"
    odd.mkdir()
    monkeypatch.setattr(backends, "_EXTRACTION_ROOT", None)
    monkeypatch.setattr(backends, "_extraction_candidates", lambda: [str(odd), str(tmp_path / "missing")])
    with pytest.raises(backends.CosimError, match="set TMPDIR") as e:
        backends.extraction_root()
    assert str(odd) in str(e.value)
