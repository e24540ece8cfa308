"""The CI recipes of docs/contract.md ("In your CI"): their command lines run as documented."""

import re
import shlex
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "contract.md"
#: the scenarios the test's copy of the project holds: the actuator ones (seconds each), not the
#: full-car ones (a minute each); the recipe's command line is run unchanged on that folder
FAST_SCENARIOS = ("fig11_force_tracking.yaml", "force_step.yaml", "alpha_disturbance.yaml")


def _ci_section() -> str:
    text = DOC.read_text()
    start = re.search(r"^## (\d+\. )?In your CI", text, re.M).start()
    end = text.find("\n## ", start + 1)
    return text[start:end if end > 0 else None]


def _jobs() -> dict:
    """The YAML blocks of the section, parsed: the GitHub workflow and the GitLab job."""
    blocks = re.findall(r"```yaml\n(.*?)```", _ci_section(), re.S)
    docs = [yaml.safe_load(b) for b in blocks]
    github = next(d for d in docs if "jobs" in d)
    gitlab = next(d for d in docs if "jobs" not in d)
    return {"github": github, "gitlab": gitlab}


def _commands(job_name: str) -> list[str]:
    jobs = _jobs()
    if job_name == "github":
        (job,) = jobs["github"]["jobs"].values()
        return [s["run"] for s in job["steps"] if "run" in s]
    (job,) = jobs["gitlab"].values()
    return list(job["script"])


def test_both_recipes_run_the_same_commands_and_publish_junit():
    gh, gl = _commands("github"), _commands("gitlab")
    assert gh == gl
    assert any(c.startswith("vga-fmu check ") and "--junit" in c for c in gh)
    assert any(c.startswith("vga-fmu test ") and "--junit" in c for c in gh)
    (job,) = _jobs()["github"]["jobs"].values()
    report = [s for s in job["steps"] if "junit" in s.get("uses", "")]
    assert report and report[0]["if"] == "success() || failure()"  # published when a check failed too
    (gl_job,) = _jobs()["gitlab"].values()
    assert gl_job["artifacts"]["when"] == "always" and gl_job["artifacts"]["reports"]["junit"] == "reports/*.xml"


@pytest.mark.e2e  # the CI recipes' commands: 8 s
def test_recipe_command_lines_run(tmp_path, fmu_paths):
    """Each ``vga-fmu`` line of the recipe, run as written in a copy of the project holding the built
    FMUs and the actuator scenarios. The ``pip install`` line is not run: this test runs in the
    environment the package is installed in."""
    (tmp_path / "scenarios").mkdir()
    for name in FAST_SCENARIOS:
        shutil.copy(ROOT / "scenarios" / name, tmp_path / "scenarios" / name)
    shutil.copytree(Path(fmu_paths["VgaActuator"]).parent, tmp_path / "fmus")  # built: `vga-fmu build` keeps them
    ran = []
    for line in _commands("github"):
        argv = shlex.split(line)
        if argv[:4] == ["python", "-m", "pip", "install"]:
            continue
        assert argv[0] == "vga-fmu", f"a recipe line this test does not know how to run: {line}"
        p = subprocess.run([sys.executable, "-m", "vga_fmu.cli", *argv[1:]], cwd=tmp_path,
                           capture_output=True, text=True, timeout=900)
        assert p.returncode == 0, f"{line}: exit {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
        ran.append(argv[1])
        if "--junit" in argv:
            report = tmp_path / argv[argv.index("--junit") + 1]
            root = ET.parse(report).getroot()
            assert root.tag == "testsuites" and int(root.get("tests")) > 0
            assert root.get("failures") == "0" and root.get("errors") == "0"
            if argv[1] == "test":
                assert sorted(s.get("name") for s in root.iter("testsuite")) == sorted(
                    Path(n).stem for n in FAST_SCENARIOS)
    assert "build" in ran and "test" in ran and "check" in ran
