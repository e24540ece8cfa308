"""Scenario YAML: loading, wiring reuse, overrides and validation (docs/scenarios.md).

:func:`load_scenario` reads a scenario file (or a mapping), merges the wiring
it names, applies overrides and validates everything that can be checked
without loading an FMU: components and their variables, causality, types and
units of every connection, that every input is fed, numbers, step sizes,
events, records, metrics and plots, and that the run fits in memory. All
problems are collected and raised together as one :class:`ScenarioError`, one
line per problem::

    scenarios/x.yaml: connections[2].to: drive.UU: VgaDrive has no variable 'UU'

The result is a :class:`Scenario`: plain data the algorithm and the backends
run from. The work is split by concern:

* :mod:`.yamlread`: reading YAML safely (UTF-8, depth, aliases, duplicate keys);
* :mod:`.problems`: collecting the messages, and which file gave each key;
* :mod:`.wirings`: wiring files, the merge, and what relative paths are relative to;
* :mod:`.components`: components, parameters, connections, input signals;
* :mod:`.sections`: simulation, record, events, metrics, plots, memory;
* :mod:`.overrides`: ``--set`` and the overrides of :func:`load_scenario`;
* :mod:`.spec`: the :class:`Scenario` data and the schema's names.

The public names in ``__all__`` are importable from here as before the split.
"""

from __future__ import annotations

import copy
from pathlib import Path

from .algorithm import order_components
from .components import check_all_fed, parse_components, parse_connections, parse_inputs
from .expect import parse as _expectations
from .overrides import apply_overrides, parse_sets
from .problems import Problems, ProblemsError, ScenarioError
from .sections import (check_resources, memory_budget, memory_estimate, parse_events, parse_metrics, parse_plots,
                       parse_record, parse_simulation)
from .signals import Signal, as_number, parse_signal
from .spec import (ALGORITHMS, BACKENDS, METRIC_OPTIONS, METRICS, SECTIONS, WIRING_DIR, WIRING_SECTIONS, Component,
                   Connection, Event, Metric, Plot, Scenario, plain_name)
from .wirings import builtin_wirings, dir_of, is_builtin, merge_wiring, read_wiring_yaml, resolve_wiring
from .yamlread import short

__all__ = ["load_scenario", "Scenario", "ScenarioError", "ProblemsError", "Component", "Connection", "Event",
           "Metric", "Plot", "apply_overrides", "parse_sets", "resolve_wiring", "builtin_wirings",
           "WIRING_DIR", "ALGORITHMS", "BACKENDS", "METRICS", "METRIC_OPTIONS", "SECTIONS", "WIRING_SECTIONS",
           "plain_name", "memory_budget", "memory_estimate", "Signal", "as_number", "parse_signal"]


def load_scenario(source, overrides: dict | None = None, backend: str = "fmu",
                  base_dir: str | Path | None = None, outputs: bool = True) -> Scenario:
    """Read, merge, override and validate a scenario; raise :class:`ScenarioError` on any problem.

    Parameters
    ----------
    source : path or mapping
        A scenario YAML file, or the already-parsed mapping (``base_dir`` then
        anchors relative paths; default the working directory).
    overrides : dict, optional
        Changes applied to the scenario before validation, so they are checked
        like the file itself. Keys:

        * ``"drive.friction": False``: parameter of a component;
        * ``"*.m_l": 400.0``: that parameter on every contract component having it;
        * ``"drive.step_multiple": 2`` (also ``fmu``, ``unconnected``);
        * ``"inputs.force.F_ref": {"constant": 3600.0}``: the signal of an input;
        * ``"simulation.stop_time": 0.4`` (``step``, ``algorithm``), ``"record.interval": 1e-3``.
    backend : "fmu" or "direct"
        The direct backend runs contract components only.
    outputs : bool
        False: the ``summary``, ``expect`` and ``plots`` sections are ignored (not validated,
        none in the result), for a use that carries neither (the SSP export).
    """
    if isinstance(source, (str, Path)):
        path = Path(source)
        fname = str(path)
        P = Problems(fname)
        doc = read_wiring_yaml(path, P, "(document)")
        base = path.resolve().parent
        default_name = path.stem
    else:
        fname = "<scenario>"
        P = Problems(fname)
        doc = copy.deepcopy(source) if isinstance(source, dict) else None
        if doc is None:
            P.add("(document)", "a scenario must be a mapping")
        base = Path(base_dir).resolve() if base_dir is not None else Path.cwd()
        default_name = "scenario"
    if doc is None:
        raise ScenarioError(P.items)
    if backend not in BACKENDS:
        P.add("(backend)", f"unknown backend {short(backend)} (known: {', '.join(BACKENDS)})")
    for k in doc:
        if k not in SECTIONS:
            P.add(str(k)[:80], f"unknown key (a scenario takes: {', '.join(SECTIONS)})")
    doc["_connections"] = []
    file_dirs = {fname: base}
    if "wiring" in doc:
        ref = doc["wiring"]
        wdoc = None
        if not isinstance(ref, str):
            P.add("wiring", f"must be a built-in wiring name ({', '.join(builtin_wirings())}) or a path")
        else:
            wpath = resolve_wiring(ref, base)
            if not wpath.is_file():
                P.add("wiring", f"no wiring {short(ref)}: not a built-in wiring "
                                f"({', '.join(builtin_wirings())}) and no file {wpath}")
            else:
                wdoc = read_wiring_yaml(wpath, P, "(document)")
                if wdoc is not None:
                    doc = merge_wiring(doc, wdoc, str(wpath), P, builtin=is_builtin(wpath))
                    file_dirs.setdefault(str(wpath), wpath.resolve().parent)
        if wdoc is None:  # without its wiring every reference to a component would be a follow-on problem
            raise ScenarioError(P.items)
    sconns = doc.get("connections", [])
    if sconns is None:
        sconns = []
    if not isinstance(sconns, list):
        P.add("connections", "must be a list of {from: component.output, to: component.input}")
        sconns = []
    doc["_connections"] = doc.get("_connections", []) + [(fname, "connections", i, c)
                                                         for i, c in enumerate(sconns)]
    if overrides:
        if not isinstance(overrides, dict):
            P.add("(overrides)", "overrides must be a mapping")
        else:
            apply_overrides(doc, overrides, P)
    if not outputs:
        doc.pop("summary", None)
        doc.pop("plots", None)
        doc.pop("expect", None)
    sc = _validate(doc, P, fname, base, default_name, backend, file_dirs)
    sc.overrides = dict(overrides or {})
    return sc


def _validate(doc, P: Problems, fname, base, default_name, backend, file_dirs) -> Scenario:
    if "name" in doc:
        name = doc["name"]
        if not plain_name(name):
            P.add("name", f"must be a plain folder name of letters, digits, '_', '-', '.', not starting "
                          f"with '.' (it names the results folder); got {short(name)}")
            name = "scenario"
    else:
        name = default_name if plain_name(default_name) else "scenario"
    description = doc.get("description", "")
    if not isinstance(description, str):
        P.add("description", "must be text")
        description = ""

    comps = parse_components(doc, P, backend, file_dirs, base)
    sim = parse_simulation(doc, P, comps)
    claimed: set = set()  # inputs a connection or a signal is meant for (valid or not)
    n0 = len(P)
    conns, fed = parse_connections(doc, P, comps, claimed)
    inputs = parse_inputs(doc.get("inputs"), "inputs", P, comps, base, fed_by_connection=fed, claimed=claimed,
                     dir_for=lambda path: dir_of(P, path, file_dirs, base))
    if len(P) == n0 and not P.broken:  # else an input may be unfed only because of a problem reported
        check_all_fed(comps, claimed, P)
    stop, step, algorithm = sim
    if algorithm == "gauss-seidel" and not P.items:
        try:
            order_components(comps, conns)
        except ValueError as e:
            P.add("connections", str(e))
    rec_interval, record = parse_record(doc, P, comps, inputs, step, stop)
    check_resources(P, stop, step, rec_interval, record, inputs)
    events = parse_events(doc, P, comps, inputs, step, stop, base)
    metrics = parse_metrics(doc, P, record, stop, comps=comps, dt=rec_interval * step)
    plots = parse_plots(doc, P, record)
    summary_names = list(doc["summary"]) if isinstance(doc.get("summary"), dict) else []
    expectations = _expectations(doc, P, summary_names)
    if P.items:
        raise ScenarioError(P.items)
    return Scenario(name=name, description=description, source=fname, components=comps,
                    connections=conns, inputs=inputs, stop_time=stop, step=step, algorithm=algorithm,
                    record_interval=rec_interval, record=record, events=events, metrics=metrics,
                    plots=plots, base_dir=base, expectations=expectations)
