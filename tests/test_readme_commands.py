"""Every command block of the README and of docs/usage.md (its detail), run as a new user would (a fresh working folder that holds the
project's scenarios/, sweeps/ and fmus/), each command as the README writes it.

Fast variants, where a command is long, append options to the README's own command (listed in
:data:`FAST`, with the reason); the e2e tier (``test_readme_command_in_full``) runs each of those in
full, and ``VGA_FMU_SLOW_DOCS=1`` runs every command in full in the default one too. Not run:
``python -m pip install ...`` (this test runs in the environment that exact command made; .ci/run
executes it) and ``python -m pytest`` (this suite itself).
"""

from __future__ import annotations

import math
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
SLOW = os.environ.get("VGA_FMU_SLOW_DOCS", "") not in ("", "0")

#: README command -> (appended options, why); a value of None: checked with ``vga-fmu validate``
#: (the scenario and its options) unless VGA_FMU_SLOW_DOCS is set
FAST = {
    "vga-fmu run scenarios/full_car_cornering.yaml": None,  # its metrics need 8 of its 10 s
    "vga-fmu run scenarios/full_car_braking.yaml": None,  # its metrics need 5 of its 8 s
    "vga-fmu run scenarios/full_car_iso8608_C.yaml": None,  # its metrics need the whole 12 s
    "vga-fmu paper": ("--only 4,5,7", "Figs. 6, 11, 12 run FMUs and 90 co-simulations"),
    "vga-fmu run scenarios/quarter_car_iso8608_C.yaml": None,  # its metrics need the whole 12 s
    "vga-fmu run scenarios/full_car_bump_left.yaml": None,  # three full cars over 3 s
    "vga-fmu check fmus/*.fmu --junit check.xml": ("--quick", "the behaviour checks run all twelve FMUs"),
}
#: sweeps that are loaded, not run, unless VGA_FMU_SLOW_DOCS is set: command -> their number of points
SWEEPS = {"vga-fmu sweep sweeps/fig12_power.yaml --workers 2": 90,  # 90 co-simulations of five FMUs
          "vga-fmu sweep sweeps/full_car_map.yaml --workers 2": 9}  # 9 x 12 s of three full cars
FIG12_SWEEP = "vga-fmu sweep sweeps/fig12_power.yaml --workers 2"
#: `vga-fmu test scenarios/`: run on the actuator scenarios only unless VGA_FMU_SLOW_DOCS is set (the
#: quarter- and full-car ones take minutes; each of their expectations was measured on a full run)
TEST_ALL = "vga-fmu test scenarios/ --junit report.xml"
FAST_SCENARIOS = ("fig11_force_tracking.yaml", "force_step.yaml", "alpha_disturbance.yaml")


#: the pages whose command blocks are run: the front page and its detail
PAGES = ("README.md", "docs/usage.md")


def readme_blocks(lang: str) -> list[str]:
    out = []
    for page in PAGES:
        text = (ROOT / page).read_text()
        out += [m.group(1) for m in re.finditer(rf"^```{lang}\n(.*?)^```", text, re.M | re.S)]
    return out


def readme_commands() -> list[str]:
    out = []
    for block in readme_blocks("sh"):
        for line in block.splitlines():
            line = re.sub(r"\s+#\s.*$", "", line).strip()
            for part in (p.strip() for p in line.split("&&")):
                if part and part not in out:  # a command on both pages runs once
                    out.append(part)
    return out


COMMANDS = readme_commands()


@pytest.fixture(scope="module")
def workdir(tmp_path_factory, fmu_paths):
    """A working folder as a user's: the project's scenarios, sweeps and built FMUs (``fmu_paths``:
    fmus/ built, once for all workers), nothing else."""
    d = tmp_path_factory.mktemp("user")
    for name in ("scenarios", "sweeps", "fmus", "benchmarks"):
        (d / name).symlink_to(ROOT / name)
    (d / "supplier").mkdir()  # the README's "a supplier's FMU": here a copy of the built one
    shutil.copy(ROOT / "fmus" / "VgaActuator.fmu", d / "supplier" / "VgaActuator.fmu")
    shutil.copy(ROOT / "fmus" / "VgaActuator.fmu", d / "my_build.fmu")  # docs/contract.md's own build
    with open(d / "inputs.csv", "w") as f:  # the README's inputs.csv: time, F_ref, alpha (Fig. 11)
        f.write("time,F_ref,alpha\n")
        for k in range(10001):
            t = k * 1e-3
            f.write(f"{t!r},{350 * 9.81 + 200 * math.sin(2 * math.pi * 10 * t)!r},0.0\n")
    return d


def _argv(cmd: str, cwd: Path | None = None) -> list[str]:
    """The command's words as a shell gives them to the program (a ``*`` pattern expanded in ``cwd``)."""
    argv = []
    for word in shlex.split(cmd):
        hits = sorted(str(p.relative_to(cwd)) for p in cwd.glob(word)) if cwd is not None and "*" in word else []
        argv += hits or [word]
    if argv[0] == "python":
        argv[0] = sys.executable
    elif (BIN / argv[0]).exists():
        argv[0] = str(BIN / argv[0])
    return argv


def test_the_readme_has_the_commands_this_test_knows():
    assert len(COMMANDS) >= 15
    for key in FAST:
        assert key in COMMANDS or any(c.startswith(key) for c in COMMANDS), f"README no longer runs {key!r}"
    assert all(cmd in COMMANDS for cmd in SWEEPS)


@pytest.mark.parametrize("cmd", COMMANDS)
def test_readme_command(workdir, cmd):
    _run(workdir, cmd, SLOW)


#: the commands the default tier runs in a fast variant (or only loads, or validates)
SHORTENED = [c for c in COMMANDS if c in FAST or c in SWEEPS or c == TEST_ALL]


@pytest.mark.e2e
@pytest.mark.parametrize("cmd", SHORTENED)
def test_readme_command_in_full(workdir, cmd):
    _run(workdir, cmd, True)


def _run(workdir, cmd, slow: bool):
    if cmd.startswith("python -m pip install"):
        pytest.skip("this test runs in the environment this command made (.ci/run executes it)")
    if cmd == "python -m pytest":
        pytest.skip("the test suite itself")
    argv = _argv(cmd, workdir)
    if cmd in SWEEPS and not slow:
        from vga_fmu import sweep

        sw = sweep.load(workdir / argv[2])  # the sweep file loads and names the shipped scenario
        assert len(sw.points) == SWEEPS[cmd]
        return
    if cmd == FIG12_SWEEP and slow and (workdir / "results" / "paper" / "fig12_sweep").is_dir():
        # `vga-fmu paper` ran this sweep as its Fig. 12: the same command resumes from its cache there
        # (every point cached, the table and plot written again): the 90 co-simulations run once
        argv += ["--out", "results/paper/fig12_sweep"]
    if cmd == TEST_ALL and not slow:  # the same command on a folder of the actuator scenarios
        fast = workdir / "fast_scenarios"
        fast.mkdir(exist_ok=True)
        for name in FAST_SCENARIOS:
            if not (fast / name).exists():
                (fast / name).symlink_to(ROOT / "scenarios" / name)
        argv[2] = "fast_scenarios/"
    if cmd.startswith("vga-fmu compare result.csv"):  # "your tool's CSV": here the reference's own numbers
        shutil.copy(workdir / "refs" / "VgaActuator_ref.csv", workdir / "result.csv")
    fast = FAST.get(cmd, ())
    if fast is None and not slow:
        argv[1] = "validate"  # vga-fmu validate SCENARIO: the scenario and options are right
    elif fast and not slow:
        argv += shlex.split(fast[0])
    r = subprocess.run(argv, cwd=workdir, capture_output=True, text=True, timeout=3600 if slow else 600)
    assert r.returncode == 0, f"{cmd}\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    if argv[1:2] == ["run"]:
        assert "per-step code:" in r.stdout
        wrote = [ln for ln in r.stdout.splitlines() if ln.startswith("wrote ")]
        assert wrote and "report.html" in wrote[-1]
    if cmd.startswith("fmpy simulate"):
        head = (workdir / "results.csv").read_text().splitlines()[:2]
        assert "F_act" in head[0] and len((workdir / "results.csv").read_text().splitlines()) > 10000
    if cmd == "vga-fmu --version":
        from vga_fmu import __version__

        assert r.stdout.strip() == f"vga-fmu {__version__}"


def test_readme_python_block(workdir):
    """The fmpy block of docs/usage.md, as written, in a fresh process in a user's folder: it builds its
    own input and reads every output it names."""
    (block,) = [b for b in readme_blocks("python") if "simulate_fmu" in b]
    r = subprocess.run([sys.executable, "-c", block], cwd=workdir, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "F_act at 10 s:" in r.stdout and "saturated: 0" in r.stdout, r.stdout


# --- the code blocks of docs/*.md ------------------------------------------------------------------
#: a block whose first lines hold this comment is not run; the doc shows why
NOT_RUN = re.compile(r"^#\s*not run by the docs test:\s*(\S.*)$", re.M)
#: words of a synopsis line and the files they stand for in the working folder
PLACEHOLDERS = {"SCENARIO": "scenarios/fig12_power.yaml", "DIR": "results/docs_out"}
#: and absolute paths that stand for the user's, inside words (--set actuator.fmu=PATH), under the working folder
PATHS = {"/path/to/VgaActuator.fmu": "fmus/VgaActuator.fmu"}
#: commands that run for minutes, bounded unless VGA_FMU_SLOW_DOCS is set: prefix -> (how, why); how is
#: "validate" (vga-fmu validate of the same scenario and options), "skip", or options to append
DOC_FAST = {
    "vga-fmu run scenarios/full_car_": ("validate", "three full cars for 8-12 s: minutes"),
    "vga-fmu sweep ": ("load", "a sweep of 9 to 90 co-simulations"),
    "python -m vga_fmu.sweep.report results/sweeps/": ("skip", "needs the sweep's results"),
    "python benchmarks/em_motor_constant.py": ("skip", "needs the three full-car runs"),
    "python benchmarks/bench_full_car.py": ("--stop 0.5 --repeat 1", "a benchmark: 3 x 5 s"),
    "vga-fmu paper --only 12": ("skip", "Fig. 12 from a 90-point sweep"),
    "vga-fmu paper": ("--only 4,5,7", "Figs. 6, 11, 12 run FMUs and 90 co-simulations"),
    "vga-fmu test scenarios/ ": ("fast", "the quarter- and full-car scenarios take minutes"),
}
#: Python blocks bounded likewise: (doc, a line of the block) -> why
DOC_FAST_PY = {("sweeps.md", "sweep.run(sw"): "a 90-point sweep"}


def doc_blocks(path: Path, lang: str) -> list[tuple[int, str]]:
    """(line of the opening fence, text) of each ``lang`` block of a Markdown file."""
    text = path.read_text()
    return [(text.count("\n", 0, m.start()) + 1, m.group(1))
            for m in re.finditer(rf"^```{lang}\n(.*?)^```", text, re.M | re.S)]


def block_commands(block: str) -> list[str]:
    """The commands of a shell block: continuation lines joined, comments dropped, ``&&`` split."""
    out = []
    for line in block.replace("\\\n", " ").splitlines():
        line = re.sub(r"(^|\s+)#(\s.*)?$", "", line).strip()
        if line.endswith("&"):  # a background process: not a command a test waits for
            line = line[:-1].strip()
        out += [p.strip() for p in line.split("&&") if p.strip()]
    return out


def _doc_cases():
    cases = []
    for path in sorted((ROOT / "docs").glob("*.md")):
        for line, lang, block in sorted((line, lang, block) for lang in ("sh", "python")
                                        for line, block in doc_blocks(path, lang)):
            why = NOT_RUN.search("\n".join(block.splitlines()[:3]))
            cases.append(pytest.param(path.name, line, lang, block, why.group(1) if why else None,
                                      id=f"{path.name}:{line}", marks=pytest.mark.e2e))
    return cases


def _bound(cmd: str):
    for prefix, (how, why) in DOC_FAST.items():
        if cmd.startswith(prefix) or cmd == prefix.strip():
            return how, why
    return None, None


def _doc_command(workdir: Path, cmd: str) -> None:
    cmd = re.sub(r"\[([^\[\]]*)\]", r"\1", cmd)  # optional parts of a synopsis: given
    for path, ours in PATHS.items():
        cmd = cmd.replace(path, str(workdir / ours))
    words = [PLACEHOLDERS.get(w, w) for w in shlex.split(cmd)]
    how, why = (None, None) if SLOW else _bound(cmd)
    if how == "skip":
        pytest.skip(f"{cmd}: {why} (VGA_FMU_SLOW_DOCS=1 runs it)")
    argv = _argv(shlex.join(words), workdir)
    if how == "load":
        from vga_fmu import sweep

        assert sweep.load(workdir / words[2]).points
        return
    if how == "validate":
        argv[1] = "validate"
        while "--out" in argv:  # the scenario and its --set options; nothing is written
            i = argv.index("--out")
            del argv[i:i + 2]
    elif how == "fast":
        fast = workdir / "fast_scenarios"
        fast.mkdir(exist_ok=True)
        for name in FAST_SCENARIOS:
            if not (fast / name).exists():
                (fast / name).symlink_to(ROOT / "scenarios" / name)
        argv[2] = "fast_scenarios/"
    elif how:
        argv += shlex.split(how)
    if words[:2] == ["vga-fmu", "compare"] and not (workdir / words[2]).exists():  # "your tool's CSV"
        shutil.copy(workdir / words[3], workdir / words[2])
    r = subprocess.run(argv, cwd=workdir, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"{cmd}\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"


@pytest.mark.parametrize("doc, line, lang, block, not_run", _doc_cases())
def test_doc_block(workdir, doc, line, lang, block, not_run):
    """Each shell and Python block of docs/*.md, as written, in a user's working folder (in the doc's
    order: a later block may use an earlier one's files); a block that cannot run here says why in its
    first lines, and long commands are bounded as the README's are."""
    if not_run:
        pytest.skip(f"docs/{doc}:{line}: {not_run}")
    if lang == "sh":
        for cmd in block_commands(block):
            _doc_command(workdir, cmd)
        return
    slow = [why for (d, frag), why in DOC_FAST_PY.items() if d == doc and frag in block]
    if slow and not SLOW:
        pytest.skip(f"docs/{doc}:{line}: {slow[0]} (VGA_FMU_SLOW_DOCS=1 runs it)")
    r = subprocess.run([sys.executable, "-c", block], cwd=workdir, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"docs/{doc}:{line}\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"


def test_the_docs_blocks_are_found():
    cases = _doc_cases()
    assert len(cases) >= 20
    assert all(case.values[4] is None or len(case.values[4]) > 10 for case in cases)  # a reason, not a tag
