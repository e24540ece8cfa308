"""Reference results for other hosts, in the FMI cross-check layout, and comparing a result with them.

The FMI community exchanges compatibility information as, per FMU,
``<Model>_in.csv`` (the input signals), ``<Model>_ref.csv`` (the exporter's
result), ``<Model>_ref.opt`` (``StartTime``, ``StopTime``, ``StepSize``,
``RelTol``, optional ``AbsTol``) and a README (the fmi-cross-check repository's
rules). ``vga-fmu reference FMU... -o DIR`` writes these files for each FMU
into ``DIR`` (``<Model>_README.md`` beside them); :func:`check_reference`
runs an FMU on its ``_in.csv`` with fmpy and compares it with ``_ref.csv``;
``vga-fmu compare RESULT.csv DIR/<Model>_ref.csv`` compares the CSV a user's
own tool wrote.

CSV (the cross-check rules): comma separated, the first line the quoted
variable names, the first column ``time`` (non-decreasing), numbers as C
floating-point literals, no units, no comments.

Comparison (:func:`compare_arrays`): the result is interpolated linearly onto
the reference's time points (the cross-check rule for intermediate values); it
must cover ``StartTime`` to ``StopTime``. A variable passes when its largest
deviation ``max |y - y_ref|`` is at most ``AbsTol + RelTol * max |y_ref|``
(the tolerance relative to the signal's magnitude over the run, so that a
signal passing through zero is not held to zero). Outputs are sampled the way
fmpy's ``simulate_fmu`` samples them: after ``doStep`` has reached t, before the
inputs at t are set.

What cannot be a reference is refused (:class:`ReferenceError`, exit 2), never
compared: a ``_ref.csv`` or ``_in.csv`` holding ``inf`` or ``nan``; a RelTol that is
not finite and positive or is larger than :data:`MAX_REL_TOL`; an AbsTol that is
negative, not finite or larger than :data:`MAX_ABS_TOL`; a StepSize that is not
positive, or StartTime, StopTime and StepSize that make more than
:data:`MAX_STEPS` steps; a reference holding no variable besides the time (it
would compare nothing). The files are read only when they are regular files of
at most :data:`MAX_INPUT_BYTES` (a device or FIFO is refused, naming it).
``vga-fmu reference -o DIR`` writes into an empty (or new) folder, or one it
wrote before (its marker :data:`MARKER` lists the files); a folder holding
anything else is refused before anything runs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .checks import CheckResult, format_value

#: RelTol and AbsTol written into each _ref.opt (see README text: the same FMU on another host
#: agrees to rounding; 1e-4 of the signal's magnitude leaves room for another libm or compiler and
#: still catches an input applied one communication step late)
REL_TOL, ABS_TOL = 1e-4, 1e-9
#: the cross-check rules' limit on a CSV file
MAX_CSV_BYTES = 1 << 20
#: the largest file read as a reference, an input or a result CSV (a user's result may exceed the
#: cross-check rules' 1 MiB; beyond this it is refused unread)
MAX_INPUT_BYTES = 256 << 20
#: the largest RelTol and AbsTol accepted: beyond them a comparison passes results that are wrong
#: (RelTol 0.1: 10 % of the signal's magnitude; AbsTol: in the variable's unit, meant for signals near 0)
MAX_REL_TOL, MAX_ABS_TOL = 0.1, 1.0
#: the most communication steps (StopTime - StartTime) / StepSize a reference run may take
MAX_STEPS = 1_000_000
#: the marker of a folder written by ``vga-fmu reference -o`` (the files it wrote)
MARKER = ".vga-fmu-reference.json"


@dataclass(frozen=True)
class Recipe:
    """How a reference run of one model is made: its input signals (scenario signal forms,
    docs/scenarios.md), the run length and the communication step, and why."""

    stop_time: float
    step: float
    inputs: dict
    why: str


_FIG11_F_REF = {"sine": {"offset": 3433.5, "amplitude": 200.0, "frequency": 10.0}}
_BUMP = {"bump": {"height": 0.05, "length": 0.5, "x0": 2.0, "speed_kmh": 30.0}}

#: modelName -> reference run
RECIPES = {
    "VgaActuator": Recipe(0.2, 1e-3, {"F_ref": _FIG11_F_REF, "alpha": 0.0},
                          "the paper's Fig. 11: F_ref = m_l g + 200 N sin(2 pi 10 t) at alpha = 0 from "
                          "standstill, two periods at the validated communication step 1 ms"),
    "EmActuator": Recipe(0.2, 1e-3, {"F_ref": _FIG11_F_REF,
                                     "travel_rate": {"sine": {"amplitude": 0.1, "frequency": 2.0}}},
                         "the Fig. 11 force reference with the suspension moving at 0.1 m/s sin(2 pi 2 t)"),
    "VgaKinematics": Recipe(1.0, 1e-3, {"alpha": {"sine": {"amplitude": 0.2, "frequency": 1.0}},
                                        "gamma": {"ramp": {"start": 0.0, "stop": 1.0, "from": 0.0,
                                                           "to": 1.0}}},
                            "the arm swept from 0 to 1 rad while the wishbone swings through +-0.2 rad "
                            "(algebraic: the force and moment maps of the kinematics)"),
    "VgaDrive": Recipe(0.2, 1e-4, {"U": {"sine": {"amplitude": 10.0, "frequency": 5.0}}, "M_d": 0.0,
                                   "omega_imposed": 0.0},
                       "the motor driven by 10 V sin(2 pi 5 t) without load: current, speed, friction"),
    "VgaCurrentController": Recipe(0.1, 1e-4, {"M_ref": {"sine": {"amplitude": 5.0, "frequency": 10.0}},
                                               "I": {"sine": {"amplitude": 1.0, "frequency": 10.0}}},
                                   "a 10 Hz torque reference and a measured current in phase with it"),
    "VgaAngleController": Recipe(0.1, 1e-4, {"gamma_ref": {"sine": {"amplitude": 0.1, "frequency": 5.0}},
                                             "gamma": 0.0},
                                 "a 5 Hz arm-angle reference with the arm held at 0"),
    "VgaForceController": Recipe(0.1, 1e-4, {"F_ref": _FIG11_F_REF, "F_act": 3433.5},
                                 "the Fig. 11 force reference with the actuator force held at m_l g"),
    "QuarterCar": Recipe(1.0, 1e-3, {"F_act": 3433.5, "z_r": _BUMP},
                         "a 5 cm speed hump 2 m ahead at 30 km/h, the actuator holding the static load"),
    "Skyhook": Recipe(1.0, 1e-3, {"v_s": {"sine": {"amplitude": 0.2, "frequency": 1.5}},
                                  "travel": {"sine": {"amplitude": 0.02, "frequency": 1.5, "phase": 1.0}}},
                      "body velocity and suspension travel at the body mode (1.5 Hz)"),
    "RoadProfile": Recipe(1.0, 1e-3, {}, "the road of its default parameters (no inputs)"),
    "FullCar": Recipe(1.0, 1e-3, {"F_act_FL": 3433.5, "F_act_FR": 3433.5, "F_act_RL": 3433.5,
                                  "F_act_RR": 3433.5, "z_r_FL": _BUMP, "z_r_FR": 0.0, "z_r_RL": 0.0,
                                  "z_r_RR": 0.0, "a_x": 0.0,
                                  "a_y": {"ramp": {"start": 0.2, "stop": 0.6, "from": 0.0, "to": 2.0}}},
                      "a 5 cm hump under the front left wheel at 30 km/h while a lateral acceleration "
                      "ramps to 2 m/s2, the actuators holding the static load"),
    "FullCarController": Recipe(1.0, 1e-3, {"v_z": {"sine": {"amplitude": 0.1, "frequency": 1.5}},
                                            "pitch_rate": {"sine": {"amplitude": 0.05, "frequency": 2.0}},
                                            "roll_rate": {"sine": {"amplitude": 0.05, "frequency": 1.0}},
                                            "travel_FL": {"sine": {"amplitude": 0.01, "frequency": 1.5}},
                                            "travel_FR": 0.0, "travel_RL": 0.0, "travel_RR": 0.0,
                                            "a_x": {"step": {"time": 0.5, "before": 0.0, "after": -3.0}},
                                            "a_y": {"step": {"time": 0.25, "before": 0.0, "after": 2.0}}},
                                "heave, pitch and roll rates at the body modes, then braking and "
                                "cornering steps"),
}


class ReferenceError(ValueError):
    """A reference or result file that cannot be read or used; the message names the file."""


# ---------------------------------------------------------------- files

def read_opt(path) -> dict:
    """The settings of a ``_ref.opt`` file (``Name, value`` lines) as floats; the four required ones checked."""
    from .files import MAX_TEXT_BYTES, InputFileError, read_text

    path = Path(path)
    try:
        text = read_text(path, MAX_TEXT_BYTES, "_ref.opt file")
    except InputFileError as e:
        raise ReferenceError(str(e)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReferenceError(f"{path}: cannot read the options: {e}") from None
    opts = {}
    for i, line in enumerate(text.splitlines(), 1):
        line = line.split("//", 1)[0].strip()
        if not line:
            continue
        key, sep, value = (s.strip() for s in line.partition(","))
        if not sep:
            raise ReferenceError(f"{path}: line {i}: expected 'Name, value', got {line!r}")
        try:
            opts[key] = float(value)
        except ValueError:
            opts[key] = value  # e.g. SolverType, FixedStep
    for k in ("StartTime", "StopTime", "StepSize", "RelTol"):
        if not isinstance(opts.get(k), float) or not math.isfinite(opts[k]):
            raise ReferenceError(f"{path}: {k} is missing or not a number (a _ref.opt needs StartTime, "
                                 f"StopTime, StepSize, RelTol)")
    if "AbsTol" in opts and not isinstance(opts["AbsTol"], float):
        raise ReferenceError(f"{path}: AbsTol {opts['AbsTol']!r} is not a number")
    check_opts(opts, str(path))
    return opts


def check_tolerances(rel_tol, abs_tol, where: str) -> None:
    """Refuse a RelTol that is not finite and in (0, MAX_REL_TOL], an AbsTol not finite in [0, MAX_ABS_TOL]."""
    if not (isinstance(rel_tol, (int, float)) and math.isfinite(rel_tol) and 0 < rel_tol <= MAX_REL_TOL):
        raise ReferenceError(f"{where}: RelTol {rel_tol!r} must be a finite number > 0 and at most "
                             f"{MAX_REL_TOL:g} (a larger one passes wrong results)")
    if not (isinstance(abs_tol, (int, float)) and math.isfinite(abs_tol) and 0 <= abs_tol <= MAX_ABS_TOL):
        raise ReferenceError(f"{where}: AbsTol {abs_tol!r} must be a finite number >= 0 and at most "
                             f"{MAX_ABS_TOL:g} (a larger one passes wrong results)")


def check_opts(opts: dict, where: str) -> None:
    """Refuse options that cannot make a reference run: the interval, the step (positive, at most
    :data:`MAX_STEPS` of them), the tolerances (:func:`check_tolerances`)."""
    start, stop, step = opts["StartTime"], opts["StopTime"], opts["StepSize"]
    if not start < stop:
        raise ReferenceError(f"{where}: StartTime {start:g} must be before StopTime {stop:g}")
    if not step > 0:
        raise ReferenceError(f"{where}: StepSize {step:g} must be a positive communication step")
    if (stop - start) / step > MAX_STEPS:
        raise ReferenceError(f"{where}: StartTime {start:g}, StopTime {stop:g} and StepSize {step:g} make "
                             f"{(stop - start) / step:.3g} steps, more than the {MAX_STEPS:,} a reference run "
                             f"may take")
    check_tolerances(opts["RelTol"], opts.get("AbsTol", 0.0), where)


def read_csv(path, finite: bool = False) -> np.ndarray:
    """A cross-check CSV file as a structured array (``time`` first); refuses what cannot be compared.

    ``finite``: refuse ``inf`` and ``nan`` in every column (a reference or an input; a result may hold
    them, and then fails its comparison)."""
    from .files import InputFileError, read_text

    path = Path(path)
    try:
        lines = [ln for ln in read_text(path, MAX_INPUT_BYTES, "CSV file").splitlines() if ln.strip()]
    except InputFileError as e:
        raise ReferenceError(str(e)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReferenceError(f"{path}: cannot read: {e}") from None
    if len(lines) < 2:
        raise ReferenceError(f"{path}: needs a header line and at least one row of numbers")
    names = [n.strip().strip('"').strip() for n in lines[0].split(",")]
    if len(set(names)) != len(names) or not all(names):
        raise ReferenceError(f"{path}: the header has an empty or repeated column name: {lines[0][:200]}")
    rows = []
    for i, line in enumerate(lines[1:], 2):
        cells = line.split(",")
        if len(cells) != len(names):
            raise ReferenceError(f"{path}: line {i} has {len(cells)} values, the header {len(names)} names")
        try:
            rows.append(tuple(float(c) for c in cells))
        except ValueError:
            raise ReferenceError(f"{path}: line {i}: not a number in {line[:200]!r}") from None
    data = np.array(rows, dtype=[(n, np.float64) for n in names])
    t = data[names[0]]
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise ReferenceError(f"{path}: the first column ({names[0]}) must be the time, finite and "
                             f"non-decreasing")
    if finite:
        for n in names[1:]:
            bad = ~np.isfinite(data[n])
            if bad.any():
                k = int(np.argmax(bad))
                raise ReferenceError(f"{path}: {n} is {float(data[n][k])!r} at line {k + 2} (t = {t[k]:g} s): a "
                                     f"reference holds finite numbers only")
    return data


def csv_text(data: np.ndarray) -> str:
    """A structured array as cross-check CSV (quoted names, ``time`` first, full precision)."""
    names = data.dtype.names
    out = [",".join(f'"{n}"' for n in names)]
    cols = [data[n] for n in names]
    for row in zip(*cols):
        out.append(",".join(repr(float(v)) for v in row))
    return "\n".join(out) + "\n"


def files_for(model: str, ref_dir) -> dict:
    """The reference files of ``model`` in ``ref_dir``: flat (``DIR/<Model>_ref.csv``) or a cross-check
    model folder (``DIR/<Model>/<Model>_ref.csv``)."""
    ref_dir = Path(ref_dir)
    base = ref_dir if (ref_dir / f"{model}_ref.csv").is_file() or not (ref_dir / model).is_dir() \
        else ref_dir / model
    return {"in": base / f"{model}_in.csv", "ref": base / f"{model}_ref.csv", "opt": base / f"{model}_ref.opt"}


# ---------------------------------------------------------------- comparing

def _match(names, wanted: str) -> str | None:
    """The result column for reference variable ``wanted``: the same name, else a unique ``*.wanted``
    (a host that prefixes the instance name)."""
    if wanted in names:
        return wanted
    hits = [n for n in names if n.endswith("." + wanted)]
    return hits[0] if len(hits) == 1 else None


def compare_arrays(result: np.ndarray, reference: np.ndarray, opts: dict, units: dict | None = None,
                   what: str = "result") -> list[CheckResult]:
    """One :class:`CheckResult` per reference variable (``reference.<name>``): its worst deviation.

    Parameters
    ----------
    result, reference : structured arrays, time first
    opts : dict
        ``StartTime``, ``StopTime``, ``RelTol`` and optionally ``AbsTol`` (default 0).
    units : dict, optional
        Variable name -> unit, for the messages.
    what : str
        Names the result in messages (its file).
    """
    t0 = time.perf_counter()
    units = units or {}
    rt, tr = result.dtype.names[0], reference.dtype.names[0]
    t_res, t_ref = result[rt], reference[tr]
    start, stop = opts["StartTime"], opts["StopTime"]
    rel, abs_ = opts["RelTol"], float(opts.get("AbsTol", 0.0) or 0.0)
    slack = 1e-9 * max(1.0, abs(stop - start))
    sel = (t_ref >= start - slack) & (t_ref <= stop + slack)
    out = []
    names = [n for n in reference.dtype.names[1:]]
    if not names:
        return [CheckResult("reference", "error", message=f"the reference holds no variable besides "
                                                         f"{tr}: it compares nothing")]
    if not np.any(sel):
        return [CheckResult("reference", "error", message=f"the reference has no sample between StartTime "
                                                         f"{start:g} s and StopTime {stop:g} s")]
    if t_res.size < 2 or t_res[0] > start + slack or t_res[-1] < stop - slack:
        span = f"{t_res[0]:g} .. {t_res[-1]:g} s" if t_res.size else "no rows"
        msg = (f"{what} covers {span} ({t_res.size} rows), not the reference's StartTime {start:g} s to "
               f"StopTime {stop:g} s: run it over the whole interval")
        return [CheckResult(f"reference.{n}", "error", message=msg) for n in names]
    # repeated time points (an event): keep the value after it, as a reference interpolates
    keep = np.append(np.diff(t_res) > 0, True)
    tk = t_res[keep]
    for n in names:
        col = _match(result.dtype.names[1:], n)
        unit = units.get(n, "")
        if col is None:
            out.append(CheckResult(f"reference.{n}", "error",
                                   message=f"{what} has no column {n!r} (columns: "
                                           f"{', '.join(result.dtype.names[1:]) or 'none'})"))
            continue
        y = np.interp(t_ref[sel], tk, result[col][keep])
        y_ref = reference[n][sel]
        dev = np.abs(y - y_ref)
        scale = float(np.max(np.abs(y_ref)))
        bound = abs_ + rel * scale
        bound_text = f"<= {format_value(bound, unit)} (AbsTol {abs_:g} + RelTol {rel:g} x max|ref| " \
                     f"{format_value(scale, unit)})"
        if np.any(~np.isfinite(y)):
            k = int(np.argmax(~np.isfinite(y)))
            out.append(CheckResult(f"reference.{n}", "fail", "nan", bound_text,
                                   f"{n} is not a number at t = {t_ref[sel][k]:g} s"))
            continue
        k = int(np.argmax(dev))
        worst = float(dev[k])
        value = f"max |dev| {format_value(worst, unit)}" + (f" at t = {t_ref[sel][k]:.6g} s" if worst else "")
        if worst <= bound:
            out.append(CheckResult(f"reference.{n}", "pass", value, bound_text))
        else:
            out.append(CheckResult(f"reference.{n}", "fail", value, bound_text,
                                   f"{n} deviates from the reference by {format_value(worst, unit)} at t = "
                                   f"{t_ref[sel][k]:.6g} s ({format_value(float(y[k]), unit)} against "
                                   f"{format_value(float(y_ref[k]), unit)})"))
    share = (time.perf_counter() - t0) / max(1, len(out))
    return [CheckResult(r.name, r.status, r.value, r.bound, r.message, share) for r in out]


def compare_files(result_csv, ref_csv, opt=None, rel_tol=None, abs_tol=None) -> list[CheckResult]:
    """Compare a user's result CSV with a ``_ref.csv``; tolerances from the ``_ref.opt`` beside it
    (or ``opt``), ``rel_tol``/``abs_tol`` override them. Raises :class:`ReferenceError`."""
    ref_csv = Path(ref_csv)
    if opt is None:
        stem = ref_csv.name[:-len("_ref.csv")] if ref_csv.name.endswith("_ref.csv") else ref_csv.stem
        opt = ref_csv.with_name(f"{stem}_ref.opt")
    reference = read_csv(ref_csv, finite=True)
    if len(reference.dtype.names) < 2:
        raise ReferenceError(f"{ref_csv}: holds no variable besides {reference.dtype.names[0]}: it compares "
                             f"nothing")
    if Path(opt).exists():
        opts = read_opt(opt)
    elif rel_tol is not None:
        t = reference[reference.dtype.names[0]]
        opts = {"StartTime": float(t[0]), "StopTime": float(t[-1]), "RelTol": rel_tol}
    else:
        raise ReferenceError(f"{opt}: no options file beside the reference: give --opt or --rel-tol")
    if rel_tol is not None:
        opts["RelTol"] = float(rel_tol)
    if abs_tol is not None:
        opts["AbsTol"] = float(abs_tol)
    check_tolerances(opts["RelTol"], opts.get("AbsTol", 0.0), "--rel-tol/--abs-tol" if rel_tol is not None
                     or abs_tol is not None else str(opt))
    return compare_arrays(read_csv(result_csv), reference, opts, what=str(result_csv))


# ---------------------------------------------------------------- running an FMU

def _model(fmu_path):
    from fmpy import read_model_description

    from .fmi.archive import ArchiveError, check_archive

    try:
        check_archive(fmu_path)  # the master's archive check, before fmpy reads anything of it
    except ArchiveError as e:
        raise ReferenceError(str(e)) from None
    try:
        md = read_model_description(str(fmu_path))
    except Exception as e:  # not a zip, no modelDescription.xml, invalid XML
        raise ReferenceError(f"{fmu_path}: not an FMI 2.0 FMU that can be read: {e}") from None
    import re

    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", md.modelName or ""):  # it names the files written
        raise ReferenceError(f"{fmu_path}: modelName {md.modelName!r} cannot name reference files (letters, "
                             "digits, '_', '.', '-' only, not starting with '.'): refused")
    return md


def _units(md) -> dict:
    return {v.name: (v.unit or (v.declaredType.unit if v.declaredType else None) or "")
            for v in md.modelVariables}


def simulate(fmu_path, inputs: np.ndarray | None, opts: dict, outputs) -> np.ndarray:
    """Run an FMU with fmpy on ``inputs`` (structured array, ``time`` first; None: no inputs), extracted
    by the master's safe extraction into a folder it loads from (whatever TMPDIR holds) and removed
    afterwards. Raises :class:`ReferenceError` for options :func:`check_opts` refuses."""
    from fmpy import simulate_fmu

    from .cosim.backends import extracted

    check_opts(opts, "the reference options")  # never a silent default step, never an endless run
    with extracted(fmu_path) as folder:
        return simulate_fmu(folder, start_time=opts["StartTime"], stop_time=opts["StopTime"],
                            output_interval=opts["StepSize"], input=inputs, output=list(outputs),
                            validate=False)


def check_reference(fmu_path, ref_dir) -> list[CheckResult]:
    """Run ``fmu_path`` on ``<Model>_in.csv`` of ``ref_dir`` with fmpy and compare it with
    ``<Model>_ref.csv`` within the tolerances of ``<Model>_ref.opt``.

    One :class:`CheckResult` per output variable of the reference (``reference.<name>``), naming
    it and its worst deviation; a single ``reference`` error when the FMU or the files cannot be
    read or the run fails. ``<Model>`` is the FMU's ``modelName``; the files may lie in ``ref_dir``
    or in ``ref_dir/<Model>/`` (a cross-check model folder).
    """
    t0 = time.perf_counter()
    try:
        md = _model(fmu_path)
        f = files_for(md.modelName, ref_dir)
        if not f["ref"].is_file():
            raise ReferenceError(f"{ref_dir}: no {md.modelName}_ref.csv (the reference of modelName "
                                 f"{md.modelName!r})")
        opts = read_opt(f["opt"])
        reference = read_csv(f["ref"], finite=True)
        if len(reference.dtype.names) < 2:
            raise ReferenceError(f"{f['ref']}: holds no variable besides {reference.dtype.names[0]}: it "
                                 f"compares nothing")
        inputs = read_csv(f["in"], finite=True) if f["in"].is_file() else None
        known = {v.name for v in md.modelVariables}
        bad = [n for n in reference.dtype.names[1:] if n not in known]
        if inputs is not None:
            bad += [n for n in inputs.dtype.names[1:] if n not in known]
        if bad:
            raise ReferenceError(f"{f['ref'].parent}: {', '.join(bad)}: not variables of {md.modelName}")
    except ReferenceError as e:
        return [CheckResult("reference", "error", message=str(e), seconds=time.perf_counter() - t0)]
    try:
        result = simulate(fmu_path, inputs, opts, reference.dtype.names[1:])
    except Exception as e:  # the FMU refused a call: report, do not crash the checker
        return [CheckResult("reference", "error", message=f"{fmu_path}: the run on {f['in'].name} failed: "
                                                          f"{type(e).__name__}: {e}",
                            seconds=time.perf_counter() - t0)]
    out = compare_arrays(result, reference, opts, _units(md), what=f"{Path(fmu_path).name} (run by fmpy)")
    share = (time.perf_counter() - t0) / max(1, len(out))
    return [CheckResult(r.name, r.status, r.value, r.bound, r.message, share) for r in out]


# ---------------------------------------------------------------- writing references

def reference_inputs(md, recipe: Recipe) -> np.ndarray | None:
    """The input signals of ``recipe`` sampled on its communication grid (None: the model has no
    inputs). Inputs the recipe does not name are held at their start values."""
    from .cosim.signals import parse_signal

    names = [v.name for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    if not names:
        return None
    n = int(round(recipe.stop_time / recipe.step))
    t = np.linspace(0.0, recipe.stop_time, n + 1)
    data = np.zeros(n + 1, dtype=[("time", np.float64)] + [(k, np.float64) for k in names])
    data["time"] = t
    starts = {v.name: float(v.start) if v.start is not None else 0.0 for v in md.modelVariables
              if v.name in names}
    for k in names:
        spec = recipe.inputs.get(k, starts[k])
        data[k] = np.broadcast_to(parse_signal(spec, path=f"{md.modelName}.{k}")(t), t.shape)
    return data


def default_recipe(md) -> Recipe:
    """For a model without a recipe: its inputs at their start values over its DefaultExperiment."""
    de = md.defaultExperiment
    stop = float(de.stopTime) if de is not None and de.stopTime else 1.0
    step = float(de.stepSize) if de is not None and de.stepSize else 1e-3
    return Recipe(stop, step, {}, "inputs held at their start values over the model's DefaultExperiment")


def write_reference(fmu_path, out_dir) -> list[Path]:
    """Write ``<Model>_in.csv`` (if it has inputs), ``_ref.csv``, ``_ref.opt``, ``_README.md`` and a
    plot ``_ref.png`` for one FMU into ``out_dir``, each file whole or not at all. Raises
    :class:`ReferenceError`."""
    from .files import write_bytes_atomic, write_text_atomic

    md = _model(fmu_path)
    model = md.modelName
    recipe = RECIPES.get(model) or default_recipe(md)
    outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    if not outputs:
        raise ReferenceError(f"{fmu_path}: {model} has no Real outputs to record")
    inputs = reference_inputs(md, recipe)
    opts = {"StartTime": 0.0, "StopTime": recipe.stop_time, "StepSize": recipe.step, "RelTol": REL_TOL,
            "AbsTol": ABS_TOL}
    result = simulate(fmu_path, inputs, opts, outputs)
    texts = {}
    if inputs is not None:
        texts[f"{model}_in.csv"] = csv_text(inputs)
    texts[f"{model}_ref.csv"] = csv_text(result)
    texts[f"{model}_ref.opt"] = "".join(f"{k}, {v!r}\n" for k, v in opts.items())
    for name, text in texts.items():
        if len(text.encode()) > MAX_CSV_BYTES:
            raise ReferenceError(f"{fmu_path}: {name} would be {len(text) / 1024:.0f} KiB, more than the "
                                 f"1 MiB the cross-check rules allow")
    texts[f"{model}_README.md"] = _readme(md, fmu_path, recipe, inputs, outputs, opts)
    out_dir = Path(out_dir)
    files = [write_text_atomic(out_dir / name, text) for name, text in texts.items()]
    return files + [write_bytes_atomic(out_dir / f"{model}_ref.png", _plot(md, recipe, inputs, result))]


def _plot(md, recipe: Recipe, inputs, result) -> bytes:
    """PNG of the reference run: one panel per unit (its inputs dashed, its outputs solid, a legend
    under it), two panels a row; the signals that stay constant are listed in a line under the
    panels with their value instead of a flat line each."""
    import io
    import json
    import textwrap

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from . import plotstyle as S
    from .cosim.plots import MARKERS, coinciding_series

    units = _units(md)
    series = [(inputs, n, "--", "input") for n in (inputs.dtype.names[1:] if inputs is not None else ())]
    series += [(result, n, "-", "output") for n in result.dtype.names[1:]]
    flat, groups = [], {}
    for data, name, style, kind in series:
        v = np.asarray(data[name], dtype=float)
        if v.size and float(np.nanmax(v) - np.nanmin(v)) <= 1e-12 * max(1.0, float(np.nanmax(np.abs(v)))):
            flat.append(f"{name} = {v[0]:.6g}{' ' + units[name] if units.get(name) else ''} ({kind})")
        else:
            groups.setdefault(units.get(name) or "1", []).append((data, name, style, kind))
    n = max(1, len(groups))
    cols = 2 if n > 1 else 1
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.4 * cols, 3.3 * rows), squeeze=False)
    for ax, (unit, members) in zip(axes.flat, groups.items()):
        same = coinciding_series([m[0][m[1]] for m in members])
        every = max(1, len(result) // 14)
        for i, (data, name, style, kind) in enumerate(members):
            mark = dict(marker=MARKERS[i % len(MARKERS)], markevery=(i * every // len(members), every), ms=4.5,
                        fillstyle="none") if i in same else {}  # coinciding curves: staggered markers
            ax.plot(data["time"], data[name], style, lw=1.2, color=f"C{i % 10}",
                    label=f"{name} ({kind})" if kind == "input" else name, **mark)
        ax.set_ylabel(f"[{unit}]" if len(members) > 1 else f"{members[0][1]} [{unit}]")
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
        ax.set_xlim(float(result["time"][0]), float(result["time"][-1]))
        ax.set_title(", ".join(m[1] for m in members), fontsize="medium")
        if len(members) > 1:
            S.legend_below(ax, ncol=min(len(members), 4))
    for ax in list(axes.flat)[len(groups):]:
        ax.set_visible(False)
    fig.suptitle(textwrap.fill(f"{md.modelName} reference: {recipe.why}", 110), fontsize="medium")
    fig.tight_layout()
    if flat:
        fig.text(0.5, 0.0, textwrap.fill("constant over the run: " + "; ".join(flat), 150), ha="center", va="top",
                 fontsize="small", color="0.25", gid="below-floor-note")
    fig.canvas.draw()
    meta = {S.META_KEY: json.dumps({"axes": S.axes_metadata(fig),
                                    "notes": [t.get_text() for t in fig.texts if t.get_gid() == "below-floor-note"]})}
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight", metadata=meta)
    plt.close(fig)
    return buf.getvalue()


def _readme(md, fmu_path, recipe, inputs, outputs, opts) -> str:
    import fmpy

    from . import __version__

    model = md.modelName
    ins = ", ".join(inputs.dtype.names[1:]) if inputs is not None else "none (no _in.csv)"
    rows = int(round(recipe.stop_time / recipe.step)) + 1
    return f"""# {model}: reference result

FMU `{Path(fmu_path).name}` (FMI {md.fmiVersion} co-simulation, guid `{md.guid}`, generated by
{md.generationTool or 'unknown'}), run with fmpy {fmpy.__version__} `simulate_fmu` by vga-fmu {__version__}.

Input: {recipe.why}. Inputs: {ins}; sampled every {recipe.step:g} s (`{model}_in.csv`, linear
between samples). Outputs in `{model}_ref.csv`: {', '.join(outputs)}; {rows} rows, t = 0 to
{recipe.stop_time:g} s, each output sampled after `fmi2DoStep` reached t and before the inputs at t are
set (fmpy's order).

`{model}_ref.opt`: StartTime {opts['StartTime']:g}, StopTime {opts['StopTime']:g}, StepSize {opts['StepSize']:g}
(fixed communication step), RelTol {opts['RelTol']:g}, AbsTol {opts['AbsTol']:g}. A variable agrees when its
largest deviation, the result interpolated linearly onto these time points, is at most
AbsTol + RelTol x max |ref| over the run. The same FMU on another host agrees to rounding; RelTol 1e-4
leaves room for another compiler or libm and still catches an input applied one step late.

Check an FMU against this: `vga-fmu check {model}.fmu --reference DIR`; compare the CSV your own tool
wrote (time first, columns named as the variables): `vga-fmu compare RESULT.csv DIR/{model}_ref.csv`.
"""
