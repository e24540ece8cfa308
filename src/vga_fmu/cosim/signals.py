"""External input signals of a scenario: constant, step, ramp, sine, chirp, table, sum.

Every signal is a pure function of time, evaluated vectorised on numpy arrays
(the master samples each signal once on the whole communication grid before
the run, so a signal costs nothing per step). Scalars work too.

YAML forms (docs/scenarios.md, "Signals"); times in s, values in the unit of
the input they feed:

* ``3433.5`` or ``{constant: 3433.5}``
* ``{step: {time: 0.05, before: 0.0, after: 100.0}}`` (``after`` from ``time`` on)
* ``{ramp: {start: 0.0, stop: 0.1, from: 0.0, to: 1.0}}`` (held outside [start, stop])
* ``{sine: {amplitude: 200, frequency: 10, phase: 0, offset: 0, start: 0}}``
  (phase in rad; ``offset`` before ``start``)
* ``{chirp: {amplitude: 1, f0: 1, f1: 20, duration: 1, offset: 0, start: 0}}``
  (linear sweep f0 -> f1 over ``duration``, then f1 with a continuous phase)
* ``{table: {time: [...], values: [...]}}`` or
  ``{table: {file: data.csv, column: F_ref, time_column: time}}``: linear
  interpolation, the end values held outside the table
* ``{sum: [signal, signal, ...]}``
* road heights under the tyre (m), from :mod:`vga_fmu.vehicle.roadgen` (the generator
  the RoadProfile FMU runs too): ``{iso8608: {class: C, speed_kmh: 80,
  duration: 12, seed: 1}}`` (``speed`` in m/s instead of ``speed_kmh``,
  ``length`` in m instead of ``duration``; ``band``, ``waviness``),
  ``{bump: {height: 0.05, length: 0.5, x0: 10, speed_kmh: 30}}``,
  ``{pothole: {depth: 0.05, ...}}``
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

import numpy as np

from .yamlread import short


class Signal:
    """A signal y(t); ``signal(t)`` takes a float or an array of times [s]."""

    kind = "signal"

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        y = self._eval(t)
        return float(y) if y.ndim == 0 else y

    def _eval(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


class Constant(Signal):
    kind = "constant"

    def __init__(self, value: float):
        self.value = float(value)

    def _eval(self, t):
        return np.full(t.shape, self.value)


class Step(Signal):
    kind = "step"

    def __init__(self, time: float, before: float, after: float):
        self.time, self.before, self.after = float(time), float(before), float(after)

    def _eval(self, t):
        # a tolerance of 1e-9 s so that a step time on the grid is hit exactly
        return np.where(t >= self.time - 1e-9, self.after, self.before)


class Ramp(Signal):
    kind = "ramp"

    def __init__(self, start: float, stop: float, from_: float, to: float):
        self.start, self.stop, self.from_, self.to = float(start), float(stop), float(from_), float(to)

    def _eval(self, t):
        s = np.clip((t - self.start) / (self.stop - self.start), 0.0, 1.0)
        return self.from_ + (self.to - self.from_) * s


class Sine(Signal):
    kind = "sine"

    def __init__(self, amplitude: float, frequency: float, phase: float = 0.0, offset: float = 0.0,
                 start: float = 0.0):
        self.amplitude, self.frequency = float(amplitude), float(frequency)
        self.phase, self.offset, self.start = float(phase), float(offset), float(start)

    def _eval(self, t):
        tau = t - self.start
        y = self.offset + self.amplitude * np.sin(2.0 * math.pi * self.frequency * tau + self.phase)
        return np.where(tau >= -1e-12, y, self.offset)


class Chirp(Signal):
    """Linear chirp: instantaneous frequency f0 + (f1 - f0) tau / duration, then f1."""

    kind = "chirp"

    def __init__(self, amplitude: float, f0: float, f1: float, duration: float, offset: float = 0.0,
                 start: float = 0.0):
        self.amplitude, self.f0, self.f1 = float(amplitude), float(f0), float(f1)
        self.duration, self.offset, self.start = float(duration), float(offset), float(start)

    def phase(self, tau):
        """Phase 2 pi integral of the instantaneous frequency [rad]."""
        tau = np.asarray(tau, dtype=float)
        T = self.duration
        k = (self.f1 - self.f0) / T
        inside = self.f0 * tau + 0.5 * k * tau * tau
        after = self.f0 * T + 0.5 * k * T * T + self.f1 * (tau - T)
        return 2.0 * math.pi * np.where(tau <= T, inside, after)

    def _eval(self, t):
        tau = t - self.start
        y = self.offset + self.amplitude * np.sin(self.phase(np.maximum(tau, 0.0)))
        return np.where(tau >= -1e-12, y, self.offset)


class Table(Signal):
    """Linear interpolation in (time, value) pairs; end values held outside."""

    kind = "table"

    def __init__(self, time, values, source: str = "inline"):
        self.time = np.asarray(time, dtype=float)
        self.values = np.asarray(values, dtype=float)
        self.source = source

    def _eval(self, t):
        return np.interp(t, self.time, self.values)


class Sum(Signal):
    kind = "sum"

    def __init__(self, terms):
        self.terms = list(terms)

    def _eval(self, t):
        y = np.zeros(t.shape)
        for s in self.terms:
            y = y + s._eval(t)
        return y


class Road(Signal):
    """Road height under the tyre (kinds ``iso8608``, ``bump``, ``pothole``).

    ``parameters`` are those of the RoadProfile FMU (:class:`vga_fmu.vehicle.roadgen.RoadParameters`);
    the signal is :class:`vga_fmu.vehicle.roadgen.RoadSource` built from them, evaluated on the
    grid by :func:`vga_fmu.vehicle.road.road_signal`: the FMU with these parameters gives the same values.
    """

    def __init__(self, kind: str, parameters: dict):
        from ..vehicle.roadgen import RoadParameters, RoadSource

        self.kind = kind
        self.parameters = dict(parameters)
        self.source = RoadSource.from_parameters(RoadParameters(**self.parameters))

    def _eval(self, t):
        from ..vehicle.road import road_signal

        return road_signal(self.source, t)


# --- parsing -------------------------------------------------------------------

class SignalError(ValueError):
    """A malformed signal; ``problems`` is a list of (key path, message)."""

    def __init__(self, problems):
        self.problems = list(problems)
        super().__init__("; ".join(f"{p}: {m}" for p, m in self.problems))


#: kind -> (required keys, optional keys with defaults)
_FIELDS = {
    "step": (("time", "before", "after"), {}),
    "ramp": (("start", "stop", "from", "to"), {}),
    "sine": (("amplitude", "frequency"), {"phase": 0.0, "offset": 0.0, "start": 0.0}),
    "chirp": (("amplitude", "f0", "f1", "duration"), {"offset": 0.0, "start": 0.0}),
}
KINDS = ("constant", "step", "ramp", "sine", "chirp", "table", "sum", "iso8608", "bump", "pothole")
#: road kinds -> (required keys, optional keys with defaults); plus exactly one of speed / speed_kmh
#: (and, for iso8608, one of length / duration)
_ROAD_FIELDS = {
    "iso8608": (("class",), {"seed": 0, "band": None, "waviness": 2.0}),
    "bump": (("height",), {"length": 0.5, "x0": 10.0}),
    "pothole": (("depth",), {"length": 0.5, "x0": 10.0}),
}
#: most harmonics an iso8608 signal may have (a sample costs one cosine per harmonic)
MAX_HARMONICS = 20000


_FLOAT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


#: largest magnitude of a number in a signal (times, values, amplitudes, frequencies)
MAX_ABS = 1e15


def as_number(value) -> float | None:
    """``value`` as a float, or None if it is not a number.

    Accepts ints and floats (not booleans) and strings such as ``"1e-4"``, which
    PyYAML (YAML 1.1) reads as a string when the mantissa has no dot.
    """
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str) and _FLOAT.match(value.strip()):
        return float(value)
    return None


def _number(value, path, problems):
    v = as_number(value)
    if v is None:
        problems.append((path, f"must be a number, got {short(value)}"))
        return None
    if not math.isfinite(v):
        problems.append((path, f"must be a finite number, got {short(value)}"))
        return None
    if abs(v) > MAX_ABS:
        problems.append((path, f"{v:g} is larger in magnitude than the {MAX_ABS:g} a signal value may be "
                               f"(limit {MAX_ABS:g}: beyond it the sampled signal, its metrics and plots "
                               f"overflow)"))
        return None
    return v


def _read_csv(file: Path, column, time_column, path, problems):
    import io

    from ..files import MAX_TABLE_BYTES, InputFileError, open_input

    try:  # a regular file of at most MAX_TABLE_BYTES (not /dev/zero, not a FIFO nobody writes)
        with open_input(file, MAX_TABLE_BYTES, "table file") as raw:
            with io.TextIOWrapper(raw, encoding="utf-8", newline="") as fh:
                rows = list(csv.reader(fh))
    except InputFileError as e:
        problems.append((f"{path}.file", str(e)))
        return None
    except OSError as e:
        problems.append((f"{path}.file", f"cannot read {file}: {e.strerror or e}"))
        return None
    except UnicodeDecodeError as e:
        problems.append((f"{path}.file", f"{file} is not UTF-8 text (byte offset {e.start}): a CSV table "
                                         f"must be text"))
        return None
    except csv.Error as e:
        problems.append((f"{path}.file", f"{file} is not a readable CSV table: {e}"))
        return None
    rows = [r for r in rows if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 3:
        problems.append((f"{path}.file", f"{file} needs a header line and at least two data rows"))
        return None
    header = [h.strip() for h in rows[0]]
    tcol = time_column if time_column is not None else header[0]
    if tcol not in header:
        problems.append((f"{path}.time_column", f"{file} has no column {short(tcol)} (columns: {', '.join(header)})"))
        return None
    if column is None:
        others = [h for h in header if h != tcol]
        if len(others) != 1:
            problems.append((f"{path}.column", f"{file} has several value columns, name one of: "
                                               f"{', '.join(others)}"))
            return None
        column = others[0]
    if column not in header:
        problems.append((f"{path}.column", f"{file} has no column {short(column)} (columns: {', '.join(header)})"))
        return None
    it, iv = header.index(tcol), header.index(column)
    ts, vs = [], []
    for n, row in enumerate(rows[1:], start=2):
        try:
            ts.append(float(row[it]))
            vs.append(float(row[iv]))
        except (ValueError, IndexError):
            problems.append((f"{path}.file", f"{file} data row {n - 1}: not a number in column "
                                             f"{short(tcol)} or {short(column)}"))
            return None
    return ts, vs, f"{file}:{column}"


def _table(spec, path, base_dir, problems):
    if not isinstance(spec, dict):
        problems.append((path, "must be a mapping with 'time' and 'values', or 'file'"))
        return None
    unknown = set(spec) - {"time", "values", "file", "column", "time_column"}
    for k in sorted(unknown):
        problems.append((f"{path}.{k}", "unknown key (table takes time, values, or file, column, time_column)"))
    if "file" in spec:
        if not isinstance(spec["file"], str) or not spec["file"]:
            problems.append((f"{path}.file", f"must be the path of a CSV file, got {short(spec['file'])}"))
            return None
        file = Path(spec["file"])
        if not file.is_absolute() and base_dir is not None:
            file = Path(base_dir) / file
        got = _read_csv(file, spec.get("column"), spec.get("time_column"), path, problems)
        if got is None:
            return None
        ts, vs, source = got
    elif "time" in spec and "values" in spec:
        ts, vs = spec["time"], spec["values"]
        if not isinstance(ts, list) or not isinstance(vs, list):
            problems.append((path, "'time' and 'values' must be lists of numbers"))
            return None
        n0 = len(problems)
        ts = [_number(v, f"{path}.time[{i}]", problems) for i, v in enumerate(ts)]
        vs = [_number(v, f"{path}.values[{i}]", problems) for i, v in enumerate(vs)]
        if len(problems) > n0:
            return None
        source = "inline"
    else:
        problems.append((path, "needs 'time' and 'values' lists, or a CSV 'file'"))
        return None
    if len(ts) != len(vs):
        problems.append((path, f"'time' has {len(ts)} entries but 'values' has {len(vs)}"))
        return None
    if len(ts) < 2:
        problems.append((path, "needs at least two points"))
        return None
    if any(b <= a for a, b in zip(ts, ts[1:])):
        problems.append((f"{path}.time", "times must be strictly increasing"))
        return None
    return Table(ts, vs, source)


def parse_signal(spec, path: str = "signal", base_dir=None, problems=None):
    """Build a :class:`Signal` from its YAML form.

    Parameters
    ----------
    spec : number or mapping
        The YAML value (see the module docstring).
    path : str
        Key path used in messages.
    base_dir : path, optional
        Folder that relative table files are read from.
    problems : list, optional
        If given, (key path, message) pairs are appended and None is returned
        on failure; otherwise :class:`SignalError` is raised.
    """
    own = problems is None
    problems = [] if own else problems
    n0 = len(problems)
    sig = _parse(spec, path, base_dir, problems)
    if own and len(problems) > n0:
        raise SignalError(problems)
    return sig if len(problems) == n0 else None


def _parse(spec, path, base_dir, problems):
    if as_number(spec) is not None:
        v = _number(spec, path, problems)
        return None if v is None else Constant(v)
    if not isinstance(spec, dict) or len(spec) != 1:
        problems.append((path, f"a signal is a number or a mapping with one key of: {', '.join(KINDS)}; "
                               f"got {short(spec)}"))
        return None
    (kind, body), = spec.items()
    sub = f"{path}.{kind}"
    if kind == "constant":
        v = _number(body, sub, problems)
        return None if v is None else Constant(v)
    if kind == "sum":
        if not isinstance(body, list) or not body:
            problems.append((sub, "must be a non-empty list of signals"))
            return None
        terms = [_parse(s, f"{sub}[{i}]", base_dir, problems) for i, s in enumerate(body)]
        return None if any(s is None for s in terms) else Sum(terms)
    if kind == "table":
        return _table(body, sub, base_dir, problems)
    if kind in _ROAD_FIELDS:
        return _road(kind, body, sub, problems)
    if kind not in _FIELDS:
        problems.append((path, f"unknown signal kind {short(kind)} (known: {', '.join(KINDS)})"))
        return None
    if not isinstance(body, dict):
        problems.append((sub, f"must be a mapping of {', '.join(_FIELDS[kind][0])}"))
        return None
    required, optional = _FIELDS[kind]
    n0 = len(problems)
    for k in sorted(set(body) - set(required) - set(optional)):
        problems.append((f"{sub}.{k}", f"unknown key (a {kind} takes {', '.join(required + tuple(optional))})"))
    for k in required:
        if k not in body:
            problems.append((sub, f"missing key '{k}'"))
    if len(problems) > n0:
        return None
    vals = {k: _number(body[k], f"{sub}.{k}", problems) for k in required}
    vals.update({k: _number(body.get(k, d), f"{sub}.{k}", problems) for k, d in optional.items()})
    if len(problems) > n0:
        return None
    if kind == "step":
        return Step(vals["time"], vals["before"], vals["after"])
    if kind == "ramp":
        if not vals["stop"] > vals["start"]:
            problems.append((f"{sub}.stop", f"must be later than start = {vals['start']}"))
            return None
        return Ramp(vals["start"], vals["stop"], vals["from"], vals["to"])
    if kind == "sine":
        if vals["frequency"] < 0:
            problems.append((f"{sub}.frequency", "must be >= 0"))
            return None
        return Sine(**vals)
    # chirp
    if not vals["duration"] > 0:
        problems.append((f"{sub}.duration", "must be > 0"))
        return None
    if vals["f0"] < 0 or vals["f1"] < 0:
        problems.append((sub, "frequencies f0 and f1 must be >= 0"))
        return None
    return Chirp(**vals)


def _one_of(body, keys, sub, problems):
    """The one key of ``keys`` present in ``body`` (a problem if none or both)."""
    given = [k for k in keys if k in body]
    if len(given) != 1:
        problems.append((sub, f"needs exactly one of {' or '.join(keys)}"
                              + (f" (got {', '.join(given)})" if given else "")))
        return None
    return given[0]


def _road(kind, body, sub, problems):
    """An iso8608 / bump / pothole signal (:class:`Road`), its keys checked."""
    from ..vehicle.roadgen import GD_N0, N_BAND

    required, optional = _ROAD_FIELDS[kind]
    extra = ("speed", "speed_kmh", "delay") + (("length", "duration") if kind == "iso8608" else ())
    if not isinstance(body, dict):
        problems.append((sub, f"must be a mapping of {', '.join(required + extra)}"))
        return None
    n0 = len(problems)
    allowed = required + tuple(optional) + extra
    for k in sorted(set(body) - set(allowed)):
        problems.append((f"{sub}.{k}", f"unknown key (the {kind} signal takes {', '.join(allowed)})"))
    for k in required:
        if k not in body:
            problems.append((sub, f"missing key '{k}'"))
    speed_key = _one_of(body, ("speed", "speed_kmh"), sub, problems)
    len_key = _one_of(body, ("length", "duration"), sub, problems) if kind == "iso8608" else None
    if len(problems) > n0:
        return None
    speed = _number(body[speed_key], f"{sub}.{speed_key}", problems)
    if speed is not None and not speed > 0:
        problems.append((f"{sub}.{speed_key}", "must be > 0"))
        speed = None
    if speed is not None and speed_key == "speed_kmh":
        speed = speed / 3.6
    delay = _number(body.get("delay", 0.0), f"{sub}.delay", problems)  # (G4): a rear wheel
    if delay is not None and not delay >= 0:
        problems.append((f"{sub}.delay", "must be >= 0 s"))
    if len(problems) > n0:
        return None
    if kind != "iso8608":
        vals = {k: _number(body.get(k, optional.get(k)), f"{sub}.{k}", problems)
                for k in required + tuple(optional)}
        if len(problems) > n0:
            return None
        height = vals["height"] if kind == "bump" else -vals["depth"]
        if kind == "pothole" and not vals["depth"] > 0:
            problems.append((f"{sub}.depth", "must be > 0 (a pothole goes down)"))
        if not vals["length"] > 0:
            problems.append((f"{sub}.length", "must be > 0"))
        if len(problems) > n0:
            return None
        return Road(kind, {"speed": speed, "Gd_n0": 0.0, "event_x0": vals["x0"],
                           "event_length": vals["length"], "event_height": height, "road_delay": delay})
    road_class = body["class"].upper() if isinstance(body["class"], str) else ""
    if road_class not in GD_N0:
        problems.append((f"{sub}.class", f"unknown ISO 8608 class {short(body['class'])} (one of {', '.join(GD_N0)})"))
    L = _number(body[len_key], f"{sub}.{len_key}", problems)
    if L is not None and not L > 0:
        problems.append((f"{sub}.{len_key}", "must be > 0"))
    seed = _number(body.get("seed", 0), f"{sub}.seed", problems)
    if seed is not None and not (seed >= 0 and seed == int(seed)):
        problems.append((f"{sub}.seed", f"must be a whole number >= 0, got {short(body.get('seed'))}"))
    w = _number(body.get("waviness", 2.0), f"{sub}.waviness", problems)
    band = body.get("band")
    if band is None:
        band = N_BAND
    elif not (isinstance(band, list) and len(band) == 2):
        problems.append((f"{sub}.band", "must be [n_min, n_max] in cycles/m"))
        band = None
    else:
        band = [_number(b, f"{sub}.band[{i}]", problems) for i, b in enumerate(band)]
        if None not in band and not 0 < band[0] < band[1]:
            problems.append((f"{sub}.band", f"need 0 < n_min < n_max, got {band}"))
    if len(problems) > n0 or speed is None:
        return None
    L = L * speed if len_key == "duration" else L
    n_harm = int(band[1] * L) - int(band[0] * L)
    if n_harm > MAX_HARMONICS:
        problems.append((f"{sub}.{len_key}", f"a record of {L:g} m has {n_harm} harmonics in the band, more "
                                             f"than {MAX_HARMONICS} (a sample costs one cosine per harmonic): "
                                             "use a shorter record (the profile repeats after it)"))
        return None
    return Road(kind, {"speed": speed, "Gd_n0": GD_N0[road_class], "road_length": L, "road_seed": seed,
                       "n_min": band[0], "n_max": band[1], "waviness": w, "event_height": 0.0,
                       "road_delay": delay})
