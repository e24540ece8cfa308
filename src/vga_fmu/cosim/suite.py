"""Many scenarios run and their expectations reported together, for a CI (``vga-fmu test PATH...``,
its command line in :mod:`vga_fmu.cli.test`).

Each path is a scenario YAML file or a folder (its ``*.yaml`` and ``*.yml``
files, not recursing, in name order). Each scenario with an ``expect``
section is validated and run; its expectations are reported one line each in
the :mod:`vga_fmu.checks` format, then one summary line for all. A scenario
without expectations is reported as skipped and not run; one that cannot be
read or is malformed is an error (nothing of it runs), and so is a run a
component stops. ``--junit FILE`` writes one testsuite per scenario.

Exit status: 0 every expectation held, 1 one failed (or a run stopped), 2 a
path or a scenario could not be read (the others are still run and reported).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..checks import EXIT_FAIL, EXIT_PASS, EXIT_UNCHECKABLE, CheckResult, format_line, summary_line

SUFFIXES = (".yaml", ".yml")


@dataclass
class ScenarioReport:
    """The outcome of one scenario: its suite name, its results, and whether it could be read."""

    path: str
    name: str
    results: list = field(default_factory=list)
    readable: bool = True
    seconds: float = 0.0
    summary: dict = field(default_factory=dict)  # the run's summary.json content (empty if it did not run)
    metrics: dict = field(default_factory=dict)


def collect(paths) -> tuple[list[Path], list[ScenarioReport]]:
    """The scenario files under ``paths`` (files as given, folders' ``*.yaml``/``*.yml`` in name order)
    and a report for each path that is neither."""
    files, bad, seen = [], [], set()
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(f for f in p.iterdir() if f.suffix in SUFFIXES and f.is_file()
                           and not f.name.startswith("."))
            if not found:
                bad.append(ScenarioReport(str(p), p.name or str(p), [CheckResult(
                    "scenario", "error", message=f"{p}: the folder holds no scenario (*.yaml, *.yml)")],
                    readable=False))
        elif p.exists():  # a file, or a FIFO or device the scenario reader refuses by its kind
            found = [p]
        else:
            bad.append(ScenarioReport(str(p), p.stem or str(p), [CheckResult(
                "scenario", "error", message=f"{p}: no such file or folder")], readable=False))
            found = []
        for f in found:
            key = f.resolve()
            if key not in seen:
                seen.add(key)
                files.append(f)
    return files, bad


def run_one(path: Path, *, backend="fmu", overrides=None, out_dir=None, fmu_dir=None, plots=False,
            progress=False, log=None) -> ScenarioReport:
    """Validate and run one scenario; its expectations as a :class:`ScenarioReport`.

    ``progress``: show the run's progress on stderr (runs longer than a second).
    """
    from . import CosimError, ScenarioError, load_scenario, run_scenario
    from .clitools import Progress
    from .outdir import OutputError

    t0 = time.perf_counter()
    try:
        sc = load_scenario(path, overrides=overrides, backend=backend)
    except ScenarioError as e:
        return ScenarioReport(str(path), path.stem, [CheckResult("scenario", "error", message=p)
                                                     for p in e.problems], readable=False)
    rep = ScenarioReport(str(path), sc.name)
    if not sc.expectations:
        rep.results = [CheckResult("scenario", "skip", message=f"{path}: no expect section: not run")]
        return rep
    try:
        res = run_scenario(sc, backend=backend, out_dir=out_dir, fmu_dir=fmu_dir, plots=plots,
                           progress=Progress(str(path), sc.stop_time) if progress else None, log=log)
    except (CosimError, OutputError, OSError, ValueError) as e:
        rep.seconds = time.perf_counter() - t0
        rep.results = [CheckResult(f"expect.{x.metric}", "error", message=f"the run stopped: {e}",
                                   seconds=rep.seconds / len(sc.expectations)) for x in sc.expectations]
        return rep
    rep.seconds = time.perf_counter() - t0
    rep.summary, rep.metrics = res.summary, res.metrics
    share = rep.seconds / len(res.expectations)  # the run's time, shared by its checks (JUnit times)
    rep.results = [CheckResult(r.name, r.status, r.value, r.bound, r.message, share) for r in res.expectations]
    return rep


def run_all(paths, *, backend="fmu", overrides=None, out=None, fmu_dir=None, plots=False, quiet=False,
            verbose=False, stream=None) -> tuple[list[ScenarioReport], int]:
    """Run every scenario under ``paths``, printing as it goes; (reports, exit status).

    ``quiet``: no progress or per-step code lines; ``verbose``: also each run's components, connection
    delays, wall times and metrics (what ``vga-fmu run -v`` prints).
    """
    stream = sys.stdout if stream is None else stream  # the one of the moment (a redirected stdout)
    files, reports = collect(paths)
    for r in reports:
        _print(r, stream)
    names: dict = {}
    from .clitools import log_once

    log = None if quiet else log_once()  # the per-step code line once, not once per scenario
    t0 = time.perf_counter()
    for f in files:
        out_dir = None
        if out is not None:
            stem = f.stem
            names[stem] = names.get(stem, 0) + 1
            out_dir = Path(out) / (stem if names[stem] == 1 else f"{stem}-{names[stem]}")
        rep = run_one(f, backend=backend, overrides=overrides, out_dir=out_dir, fmu_dir=fmu_dir, plots=plots,
                      progress=not quiet, log=log)
        reports.append(rep)
        _print(rep, stream, verbose=verbose)
    every = [r for rep in reports for r in rep.results]
    print(summary_line(every, time.perf_counter() - t0), file=stream)
    if any(not rep.readable for rep in reports):
        return reports, EXIT_UNCHECKABLE
    return reports, EXIT_PASS if all(r.ok for r in every) else EXIT_FAIL


def _print(rep: ScenarioReport, stream, verbose: bool = False) -> None:
    print(f"{rep.path} ({rep.name}" + (f", {rep.seconds:.1f} s)" if rep.seconds else ")"), file=stream)
    from ..report import joules_text

    if verbose and rep.summary:
        from .clitools import print_metrics, rtf_text, verbose_lines

        s = rep.summary
        print(f"  {s['backend']} backend, step {s['step']:g} s, stop {s['stop_time']:g} s, "
              f"{rtf_text(s['real_time_factor'])}; per-step code: {s['provenance']['per_step_code']}", file=stream)
        for line in verbose_lines(s):
            print(line, file=stream)
        print("  metrics:", file=stream)
        print_metrics(rep.metrics, s["metric_definitions"], verbose=True, indent="    ", stream=stream)
        print("  expectations:", file=stream)

    pad = "    " if verbose and rep.summary else "  "
    for r in rep.results:
        print(f"{pad}{joules_text(format_line(r))}", file=stream)
    stream.flush()
