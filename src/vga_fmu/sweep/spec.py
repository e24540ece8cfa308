"""The sweep definition: :class:`Sweep`, its validation (:func:`from_dict`, :func:`load`) and the point functions' names.

Every problem of a sweep file is reported before anything runs, one line each,
naming the file and the key path (:class:`SweepError`).
"""

from __future__ import annotations

import importlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

DEFAULT_POINT = "vga_fmu.sweep:scenario_point"
_TOP_KEYS = {"name", "scenario", "point", "fixed", "grid", "points", "metrics", "plot", "description",
             "labels"}
_PLOT_KEYS = {"x", "y", "group", "logx", "logy", "title"}
#: the package's own point functions: the only ones a sweep file may name without --allow-import
OWN_POINTS = ("vga_fmu.sweep:scenario_point", "vga_fmu.sweep:kinematics_point",
              "vga_fmu.analysis.power:power_point", "vga_fmu.sweep:road_point", "vga_fmu.sweep:ride_point")


class SweepError(ValueError):
    """A malformed sweep: one message per problem, each naming the file and the key."""

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


@dataclass
class Sweep:
    """A validated sweep definition."""

    name: str
    points: list[dict]
    point: str = DEFAULT_POINT
    scenario: str | None = None  # absolute path of the scenario file
    metrics: list[str] | None = None
    plot: dict = field(default_factory=dict)
    source: str | None = None  # the sweep file, if any
    labels: dict = field(default_factory=dict)  # metric or key -> {label, unit} for the plot

    @property
    def keys(self) -> list[str]:
        """The value columns: every key of every point, in order of first appearance."""
        seen: dict[str, None] = {}
        for p in self.points:
            for k in p:
                seen.setdefault(k, None)
        return list(seen)

    @property
    def varying(self) -> list[str]:
        """Keys that take more than one value over the points."""
        out = []
        for k in self.keys:
            vals = {json.dumps(p.get(k), sort_keys=True) for p in self.points}
            if len(vals) > 1:
                out.append(k)
        return out


# --- loading and validation ---------------------------------------------------------

def _is_scalar(v) -> bool:
    return v is None or isinstance(v, (bool, int, float, str))


def from_dict(d, base_dir=None, name: str | None = None, source: str | None = None,
              allow_import: bool = True) -> Sweep:
    """Validate a sweep given as a dict (the parsed YAML); raise :class:`SweepError` listing every problem.

    ``allow_import``: False refuses a ``point`` outside :data:`OWN_POINTS` before importing anything
    (what ``vga-fmu sweep`` does unless given ``--allow-import``); from Python the caller decides.
    """
    from ..cosim.spec import plain_name
    from ..cosim.yamlread import short

    where = source or "<sweep>"
    problems = []

    def bad(key, msg):
        problems.append(f"{where}: {key}: {msg}")

    if not isinstance(d, dict):
        raise SweepError([f"{where}: the sweep must be a mapping of keys (name, scenario, grid, points, ...)"])
    for k in d:
        if k not in _TOP_KEYS:
            bad(k, f"unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
    base = Path(base_dir) if base_dir is not None else Path.cwd()

    scenario = d.get("scenario")
    if scenario is not None:
        if not isinstance(scenario, str):
            bad("scenario", "must be a path to a scenario file")
            scenario = None
        else:
            sp = (base / scenario).resolve()
            if not sp.is_file():
                bad("scenario", f"file not found: {sp}")
            scenario = str(sp)

    point = d.get("point", DEFAULT_POINT)
    if not isinstance(point, str) or point.count(":") != 1:
        bad("point", "must be 'module:function'")
    elif not allow_import and point not in OWN_POINTS:
        bad("point", f"{short(point)} is not one of vga-fmu's own point functions ({', '.join(OWN_POINTS)}); "
                     "a point function is code that runs with your rights: pass --allow-import to import "
                     "it (only for a sweep file you trust)")
    else:
        try:
            resolve_point(point)
        except (ImportError, AttributeError) as e:
            bad("point", f"cannot import {point}: {e}")
    if point == DEFAULT_POINT and scenario is None and "scenario" not in d:
        bad("scenario", "required by the default point function (it runs the scenario)")

    fixed = d.get("fixed", {}) or {}
    if not isinstance(fixed, dict):
        bad("fixed", "must be a mapping of key: value")
        fixed = {}
    for k, v in fixed.items():
        if not _is_scalar(v):
            bad(f"fixed.{k}", f"must be a number, boolean or string, not {type(v).__name__}")

    grid = d.get("grid")
    grid_points: list[dict] = []
    # one grid (a mapping) or several (a list of mappings): the union of their products
    grids = [] if grid is None else [("grid", grid)] if isinstance(grid, dict) else (
        [(f"grid[{j}]", g) for j, g in enumerate(grid)] if isinstance(grid, list) else None)
    if grids is None:
        bad("grid", "must be a mapping of key: [values], or a list of such mappings")
        grids = []
    for where_g, g in grids:
        if not isinstance(g, dict) or not g:
            bad(where_g, "must be a non-empty mapping of key: [values]")
            continue
        ok = True
        for k, vals in g.items():
            if not isinstance(vals, list) or not vals:
                bad(f"{where_g}.{k}", "must be a non-empty list of values")
                ok = False
                continue
            for j, v in enumerate(vals):
                if not _is_scalar(v):
                    bad(f"{where_g}.{k}[{j}]", f"must be a number, boolean or string, not {type(v).__name__}")
                    ok = False
            if k in fixed:
                bad(f"{where_g}.{k}", "also given in fixed")
        if ok:
            names = list(g)
            grid_points += [dict(zip(names, combo)) for combo in itertools.product(*(g[n] for n in names))]

    listed = d.get("points", []) or []
    list_points: list[dict] = []
    if not isinstance(listed, list):
        bad("points", "must be a list of mappings")
        listed = []
    for j, p in enumerate(listed):
        if not isinstance(p, dict) or not p:
            bad(f"points[{j}]", "must be a non-empty mapping of key: value")
            continue
        for k, v in p.items():
            if not _is_scalar(v):
                bad(f"points[{j}].{k}", f"must be a number, boolean or string, not {type(v).__name__}")
        list_points.append(dict(p))

    points = [{**fixed, **p} for p in grid_points + list_points]
    if not points and not problems:
        bad("grid", "the sweep has no points: give a grid, a list of points, or both")

    metrics = d.get("metrics")
    if metrics is not None and (not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics)):
        bad("metrics", "must be a list of metric names")
        metrics = None

    plot = d.get("plot", {}) or {}
    if not isinstance(plot, dict):
        bad("plot", "must be a mapping (x, y, group, logx, logy, title)")
        plot = {}
    for k in plot:
        if k not in _PLOT_KEYS:
            bad(f"plot.{k}", f"unknown key (known: {', '.join(sorted(_PLOT_KEYS))})")
    keys = {k for p in points for k in p}
    if "x" in plot and points and not (isinstance(plot["x"], str) and plot["x"] in keys):
        bad("plot.x", f"{short(plot['x'])} is not a key of the points ({', '.join(sorted(keys))})")
    for g in as_list(plot.get("group")):
        if points and not (isinstance(g, str) and g in keys):
            bad("plot.group", f"{short(g)} is not a key of the points")

    for j, entry in enumerate(as_list(plot.get("y"))):
        ys = entry.get("y") if isinstance(entry, dict) else entry
        if isinstance(entry, dict) and (set(entry) - {"y", "label", "x", "xlabel", "logx"}
                                        or not all(isinstance(entry.get(k, ""), str) for k in ("label", "xlabel"))):
            bad(f"plot.y[{j}]", "a panel given as a mapping takes y: [metrics], label: text, and for a trade-off "
                                "x: [one metric per y metric], xlabel: text, logx: true or false")
        elif isinstance(entry, dict) and "x" in entry and (
                len(as_list(entry["x"])) != len(as_list(ys))
                or not all(isinstance(m, str) for m in as_list(entry["x"]))):
            bad(f"plot.y[{j}].x", "must list one metric per metric of y")
        if not all(isinstance(m, str) for m in as_list(ys)) or not as_list(ys):
            bad(f"plot.y[{j}]", "must be a metric name, a list of metric names or {y: [metric names], label: text}")
    labels = d.get("labels", {}) or {}
    if not isinstance(labels, dict):
        bad("labels", "must be a mapping of metric or key: {label: text, unit: text}")
        labels = {}
    for k, v in labels.items():
        if not isinstance(v, dict) or set(v) - {"label", "unit"} or not all(isinstance(s, str) for s in v.values()):
            bad(f"labels.{k}", "must be a mapping {label: text, unit: text} (both optional)")
        elif metrics is not None and k not in keys and k not in metrics:
            bad(f"labels.{k}", f"{short(k)} is neither a key of the points nor one of the sweep's metrics")
    labels = {k: v for k, v in labels.items() if isinstance(v, dict)}
    if "name" in d:
        nm = d["name"]
        if not plain_name(nm):
            bad("name", f"must be a plain folder name of letters, digits, '_', '-', '.', not starting with '.' "
                        f"(it names the output folder results/sweeps/<name>); got {short(nm)}")
    else:
        nm = name if plain_name(name) else "sweep"
    check = getattr(resolve_point(point), "check", None) if not problems else None
    if check is not None and scenario is not None:
        # e.g. the values are the master's overrides: check each point now, before anything runs
        from ..cosim import ScenarioError

        for j, p in enumerate(points):
            try:
                check(p, scenario)
            except ScenarioError as e:
                for msg in e.problems:
                    bad(f"point {j} {p}", msg)
    if problems:
        raise SweepError(problems)
    return Sweep(name=nm, points=points, point=point, scenario=scenario, metrics=metrics,
                 plot=plot, source=source, labels=labels)


def load(path, allow_import: bool = False) -> Sweep:
    """Read and validate a sweep YAML file (safe YAML, duplicate keys refused: :mod:`vga_fmu.cosim.yamlread`).

    ``allow_import``: let the file name a point function outside :data:`OWN_POINTS`.
    """
    from ..cosim.yamlread import YamlProblem, read

    path = Path(path)
    try:
        d = read(path)
    except OSError as e:
        raise SweepError([f"{path}: (document): cannot read: {e.strerror or e}"]) from None
    except YamlProblem as e:
        raise SweepError([f"{path}: {e.path}: {e.msg}"]) from None
    return from_dict(d, base_dir=path.parent, name=path.stem, source=str(path), allow_import=allow_import)


def as_list(v) -> list:
    if v is None:
        return []
    return list(v) if isinstance(v, (list, tuple)) else [v]


def resolve_point(spec: str):
    """The point function named ``module:function``."""
    module, _, fn = spec.partition(":")
    return getattr(importlib.import_module(module), fn)


def run_point(spec: str, values: dict, scenario: str | None):
    """Worker side: run one point, never raise (the error travels back as text).

    The metrics travel back as floats (a boolean as 0 or 1); a metric that is not a number fails the
    point, naming the metric.
    """
    try:
        metrics = resolve_point(spec)(dict(values), scenario)
        return "ok", {str(k): _to_float(str(k), v) for k, v in dict(metrics).items()}
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 - reported per point
        return "error", f"{type(e).__name__}: {e}"


def _to_float(name: str, v) -> float:
    if hasattr(v, "item") and not isinstance(v, (bool, int, float)):  # numpy scalar
        v = v.item()
    if isinstance(v, (bool, int, float)):
        return float(v)
    raise TypeError(f"the point function returned the metric {name!r} = {str(v)[:40]!r}, not a number")
