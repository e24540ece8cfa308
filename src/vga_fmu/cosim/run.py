"""One entry point: :func:`run_scenario` (the CLI's ``run`` and the sweep engine call it).

Order of work: validate the scenario (nothing loaded), build missing or stale
contract FMUs (fmu backend), open every component, run the master, close every
component (always: success, error, Ctrl-C), compute the metrics, and, if an
output folder is given, write ``results.csv``, ``summary.json``, the plots and
``report.html`` (:mod:`vga_fmu.report`) into a temporary folder beside it that then replaces the output folder in one
rename: the folder holds a whole result or the previous one, never a part.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..files import dir_mode

from .algorithm import STOP, Master, connection_delays
from .backends import clean_stale_extractions
from .component import CosimError
from .locate import locate_fmus, make_component
from .manipulators import ParameterEvents, sample_inputs
from .expect import as_records, evaluate
from .metrics import compute
from .observers import Recorder
from .outdir import MANIFEST, PARTIAL, OutputError, check_out_dir, clean_stale, make_temp
from .scenario import Scenario, load_scenario

#: files a run writes (besides the plots and the manifest)
_OWN = ("results.csv", "summary.json")


@dataclass
class RunResult:
    """What a run gives back.

    Attributes
    ----------
    scenario : Scenario
        The validated scenario (overrides applied).
    data : numpy structured array
        Field ``time`` and one field per recorded variable ``component.variable``.
    summary : dict
        What ``summary.json`` holds; ``summary["metrics"]`` maps metric name -> value.
    out_dir : Path or None
        Where the files were written (None: nothing written).
    files : list of Path
    expectations : list of vga_fmu.checks.CheckResult
        One per entry of the scenario's ``expect`` section (``expect.<metric>``),
        in document order; ``passed`` is True when none failed.
    """

    scenario: Scenario
    data: np.ndarray
    summary: dict
    out_dir: Path | None = None
    files: list = field(default_factory=list)
    expectations: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """True when every expectation holds (also when there are none)."""
        return all(r.ok for r in self.expectations)

    @property
    def metrics(self) -> dict:
        return self.summary["metrics"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]


def run_scenario(scenario, *, backend: str = "fmu", overrides: dict | None = None,
                 out_dir: str | Path | None = None, fmu_dir: str | Path | None = None,
                 build: bool = True, plots: bool = True, progress=None,
                 base_dir: str | Path | None = None, log=None) -> RunResult:
    """Run a scenario and return its results; optionally write them to ``out_dir``.

    Parameters
    ----------
    scenario : path, mapping or Scenario
        A scenario YAML file, its parsed mapping, or a :class:`Scenario` from
        :func:`load_scenario` (then ``overrides`` must be empty).
    backend : "fmu" or "direct"
        ``fmu``: the FMUs through fmpy; ``direct``: the same slave classes in
        this process (contract components only).
    overrides : dict, optional
        Parameter, input and setting changes applied before validation, e.g.
        ``{"drive.friction": False, "*.m_l": 400.0,
        "inputs.force.F_ref": {"constant": 3600.0}, "simulation.step": 5e-5}``
        (syntax: :func:`vga_fmu.cosim.scenario.load_scenario`).
    out_dir : path, optional
        Folder for results.csv, summary.json, the plots and report.html; None writes nothing.
    fmu_dir : path, optional
        Folder of the contract FMUs (default ``./fmus``), rebuilt there when
        missing or stale unless ``build`` is False.
    plots : bool
        Write the scenario's PNG plots (only with ``out_dir``).
    progress : callable(k, n), optional
        Called about 100 times during the run with the step reached; its ``start()``, if it has
        one, when the master starts (after the FMU build and loading, timed apart as
        ``summary["wall_time_build_s"]``).
    base_dir : path, optional
        For a mapping: the folder relative paths (wiring, FMUs, tables) are
        read from (default: the working directory).
    log : callable(str), optional
        Told of each FMU (re)built before the run, the build's duration and the per-step code
        the run runs (compiled or pure Python; also ``summary["provenance"]``).

    Raises
    ------
    ScenarioError
        the scenario is malformed (nothing was loaded).
    CosimError
        a component failed; names component, time and the FMU's logged reason.
    """
    t_start = time.perf_counter()
    if isinstance(scenario, Scenario):
        if overrides:
            raise ValueError("overrides need a scenario file or mapping, not a loaded Scenario")
        sc = scenario
        if backend == "direct" and any(not c.contract for c in sc.components.values()):
            raise ValueError("the direct backend runs only the vga-fmu contract components")
    else:
        sc = load_scenario(scenario, overrides=overrides, backend=backend, base_dir=base_dir)
    if out_dir is not None:
        out_dir = Path(out_dir)
        clean_stale(out_dir)
        _check_out_dir(out_dir, sc)
    clean_stale_extractions()  # of killed runs (any backend: the next run of this tool cleans up)
    t_build = time.perf_counter()
    built: list = []

    def build_log(msg):
        if msg.startswith("built "):
            built.append(msg)
        if log is not None:
            log(msg)

    paths = locate_fmus(sc, fmu_dir, build=build, progress=build_log) if backend == "fmu" else {}
    t_build = time.perf_counter() - t_build
    if built and log is not None:  # the build is a stage of its own, not part of the run's time
        log(f"build: {len(built)} FMU(s) in {t_build:.1f} s")
    provenance = run_provenance(sc, backend, paths)
    if log is not None:
        log(f"per-step code: {provenance['per_step_code']}")
    inputs = sample_inputs(sc)
    rows = sc.n_steps // sc.record_interval + 1
    recorder = Recorder(sc.record, rows)
    events = ParameterEvents(sc)
    comps: dict = {}
    deferring, STOP.deferring = STOP.deferring, True  # a signal now stops between calls into FMUs
    try:
        for name, comp in sc.components.items():
            STOP.raise_pending()
            bc = make_component(comp, backend, paths.get(name))
            comps[name] = bc
            bc.open(sc.stop_time)
        master = Master(sc, comps, inputs, recorder, events)
        if hasattr(progress, "start"):  # the run's clock starts here: build and loading are not in it
            progress.start()
        t_run = time.perf_counter()
        master.run(progress)
        t_run = time.perf_counter() - t_run
    finally:
        errors = []
        for bc in comps.values():
            try:
                bc.close()
            except Exception as e:  # keep freeing the others
                errors.append(f"{bc.name}: {e}")
        STOP.deferring = deferring
    STOP.raise_pending()
    data = recorder.result()
    values, defs = compute(sc, data)
    checks = evaluate(sc.expectations, values, defs)
    wall = time.perf_counter() - t_start
    summary = {
        "scenario": sc.name,
        "description": sc.description,
        "source": sc.source,
        "backend": backend,
        "overrides": _jsonable(sc.overrides),
        "algorithm": sc.algorithm,
        "order": master.order,
        "step": sc.step,
        "stop_time": sc.stop_time,
        "step_multiples": {n: c.step_multiple for n, c in sc.components.items()},
        "connection_delays": connection_delays(sc),
        "record_interval": sc.record_interval * sc.step,
        "components": {n: {"fmu": str(paths.get(n, c.model)), "parameters": _jsonable(c.parameters)}
                       for n, c in sc.components.items()},
        "events_applied": [{"time": t, "set": f"{c}.{p}", "value": _jsonable(v)}
                           for t, c, p, v in events.applied],
        "metrics": values,
        "metric_definitions": defs,
        "expectations": as_records(sc.expectations, checks, values),
        "expectations_passed": all(r.ok for r in checks),
        "wall_time_build_s": t_build,
        "wall_time_run_s": t_run,
        "wall_time_total_s": wall,
        "real_time_factor": sc.stop_time / t_run if t_run > 0 else None,
        "python": platform.python_version(),
        "provenance": provenance,
    }
    if errors:
        summary["close_errors"] = errors
    result = RunResult(sc, data, summary, expectations=checks)
    if out_dir is not None:
        result.files = _write(out_dir, sc, data, summary, plots)
        result.out_dir = out_dir
    return result


def run_provenance(sc: Scenario, backend: str, paths: dict) -> dict:
    """Package version, git revision, per-step code path and the FMUs' build ids of a run."""
    from .. import __version__, compiled
    from ..report import fmu_guid, git_revision

    if backend == "fmu":
        codes = {}
        for name, p in paths.items():
            if sc.components[name].contract:
                codes.setdefault(compiled.fmu_status(p), []).append(name)
        code = "; ".join(codes) if len(codes) <= 1 else "; ".join(f"{k} ({', '.join(v)})" for k, v in codes.items())
        code = code or "no contract FMU"
    else:
        st = compiled.status()
        code = f"{'compiled' if st['path'] == 'compiled' else 'pure Python'} in this process ({st['reason']})"
    return {"package_version": __version__, "git_revision": git_revision(), "per_step_code": code,
            "fmus": {n: {"file": str(p), "guid": fmu_guid(p)} for n, p in paths.items()},
            "scenario_file": sc.source, "overrides": _jsonable(sc.overrides)}


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (bool, int, float, str)) or x is None:
        return x
    if isinstance(x, np.generic):
        return x.item()
    return str(x)


def _check_out_dir(out_dir: Path, sc: Scenario) -> None:
    """Refuse a folder holding anything a run did not write (it is replaced whole), or one that
    cannot be written (:func:`vga_fmu.cosim.outdir.check_out_dir`; an :class:`OutputError`)."""
    check_out_dir(out_dir)


def write_csv(path: Path, data: np.ndarray) -> None:
    names = data.dtype.names
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        cols = [data[n] for n in names]
        for row in zip(*cols):
            w.writerow([format(float(v), ".12g") for v in row])


def _write(out_dir: Path, sc: Scenario, data, summary, plots: bool) -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = make_temp(out_dir)
    os.chmod(tmp, dir_mode())  # mkdtemp makes it 0700: the result folder gets the umask's mode
    old = None
    try:
        write_csv(tmp / "results.csv", data)
        names = ["results.csv", "summary.json"]
        if plots and sc.plots:
            from .plots import write_plots

            names += [p.name for p in write_plots(sc, data, tmp)]
        names.append("report.html")
        summary = dict(summary, files=names)
        with open(tmp / "summary.json", "w") as fh:
            json.dump(_jsonable(summary), fh, indent=2, allow_nan=True)
            fh.write("\n")
        from ..report import write_run_report

        write_run_report(tmp)  # from the files just written: the same as `vga-fmu report` gives
        with open(tmp / MANIFEST, "w") as fh:  # marks the folder as this tool's (outdir.py)
            json.dump({"written_by": "vga-fmu run", "scenario": sc.name, "files": names}, fh)
            fh.write("\n")
        os.remove(tmp / PARTIAL)
        if out_dir.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-{os.getpid()}-", dir=out_dir.parent))
            os.rmdir(old)
            os.replace(out_dir, old)
        try:
            os.replace(tmp, out_dir)
        except OSError:
            if old is not None:  # put the previous results back
                os.replace(old, out_dir)
                old = None
            raise
        tmp = None
        return [out_dir / n for n in names]
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


__all__ = ["RunResult", "run_scenario", "CosimError", "OutputError"]
