"""Shared glue of the vga-fmu FMUs: a declarative pythonfmu slave.

An FMU class declares its interface (``INPUTS``, ``OUTPUTS``, ``PARAMETERS``,
``BOOLEANS``, ``FIXED``) and three small methods:

* ``make_model()``: the library object built from the parameters (the library
  validates them and raises ``ValueError`` naming the parameter and the rule);
* ``compute_outputs()``: set the output attributes from the model state and the
  current inputs (called lazily on ``fmi2GetReal``, so outputs with direct
  feedthrough follow ``fmi2SetReal`` without a step);
* ``advance(h)``: advance the model over the communication step with the inputs
  held.

An FMU may also provide ``compute_direct()``: set only the outputs that depend
directly on the inputs (those ``OUTPUTS`` declares with dependencies), with
everything that has a side effect on the FMU (as ``compute_outputs`` has). It is
called instead of ``compute_outputs`` when the model state is the one of the
last accepted outputs and only inputs changed since (fmi2SetReal after a step,
as a Gauss-Seidel master calls them), so that the outputs of the state alone
are not computed twice per step; the values are the same either way.

Semantics (docs/model.md, "FMU semantics"): outputs are always the values at
the current communication point. Errors never raise into the host (pythonfmu
turns an exception into fmi2Fatal and releases the instance): a non-finite
input or one outside its declared range (every input has one,
:data:`vga_fmu.fmi.units.INPUT_RANGES`), an invalid parameter, a step that would
need more than :data:`vga_fmu.parameters.MAX_SUBSTEPS` internal substeps, a
non-finite state or output, or an FMU state that is not this FMU's is logged
with status error, and the next ``fmi2DoStep`` returns a non-OK status (pythonfmu
0.7 reports a refused step as fmi2Discard; no earlier call can report anything
but fmi2OK or fmi2Fatal) with the model state left as it was before the step;
outputs keep their last valid values, never NaN or infinite.

Standard library (plus pythonfmu, or pythonfmu3 in the FMI 3.0 build: vga_fmu.fmi.target, bundled by
the builder) only.
"""

from __future__ import annotations

import json
import math
import os
import sys
import warnings
from operator import attrgetter


from .. import compiled
from ..linear import within
from ..parameters import MAX_STEP, MAX_SUBSTEPS, PARAMETERS, check
from . import exit_guard
from .target import Boolean, Causality, Real, SlaveBase, Status, Variability
from .units import INPUT_RANGES, SIGNALS

#: Version of the layout of the FMU state dict (``_get_fmu_state``); a state of another version or of
#: another FMU is refused by ``fmi2SetFMUstate`` (docs/model.md, "FMU semantics").
STATE_FORMAT = 1
#: the internal step parameters are those named dt_* (dt_max, dt_control, dt_vehicle, ...): a
#: communication step longer than MAX_SUBSTEPS times the smallest of them is refused, not run
STEP_PREFIX = "dt_"

_CAUSALITY = {"input": Causality.input, "parameter": Causality.parameter,
              "output": Causality.output}
_VARIABILITY = {"continuous": Variability.continuous, "fixed": Variability.fixed,
                "tunable": Variability.tunable}


def _getter(names):
    """obj -> the tuple of its attributes ``names`` (one C call: operator.attrgetter), for any length."""
    if len(names) > 1:
        return attrgetter(*names)
    if names:
        return lambda obj, _g=attrgetter(names[0]): (_g(obj),)
    return lambda obj: ()


class StepSizeWarning(UserWarning):
    """A communication step longer than the FMU's validated limit (``H_VALIDATED``), through the host
    process's Python ``warnings`` (shown once per process by default), besides the FMI log."""


class ReachWarning(UserWarning):
    """The FMU cannot follow its reference (VgaActuator: F_ref outside the force range it can reach at
    the present alpha, or the arm at its end stop), once per episode, through the host process's
    Python ``warnings`` besides the FMI log (docs/vehicle-integration.md, "When the actuator cannot
    follow")."""


def _leave_host_path_alone(resources) -> None:
    """Undo pythonfmu's ``sys.path.insert(0, resources)``.

    pythonfmu 0.7 puts the FMU's resources folder first on the host's
    ``sys.path`` before it imports the FMU script, and leaves it there. Our
    bundled ``vga_fmu`` (a subset of the package) would then shadow the host's
    own for every later import in the host and in every process it spawns
    (multiprocessing and Dask workers inherit ``sys.path``). By the time the
    slave is instantiated the FMU's modules are imported (the bundled code has
    no function-level imports), so the entry can go. Only in a loaded FMU
    (its resources hold ``slavemodule.txt``): pythonfmu's builder does its own
    clean-up when it instantiates the class to write the model description.
    """
    if resources and resources in sys.path and os.path.isfile(os.path.join(resources, "slavemodule.txt")):
        sys.path.remove(resources)


class VgaSlave(SlaveBase):
    """Base class of the vga-fmu FMUs (see the module docstring)."""

    #: (name, start, (min, max) or None: the range of vga_fmu.fmi.units.INPUT_RANGES)
    INPUTS: tuple = ()
    #: (name, names of the inputs it depends on directly)
    OUTPUTS: tuple = ()
    #: Real parameter names, from vga_fmu.parameters.PARAMETERS
    PARAMETERS: tuple = ()
    #: (name, start, description) of Boolean parameters
    BOOLEANS: tuple = ()
    #: parameters with fixed variability (all others are tunable)
    FIXED: tuple = ()
    #: default experiment (start, stop, step) [s]
    DEFAULT_STEP = 1e-4
    #: the model is a :class:`vga_fmu.coupling.Coupled`: inputs continued over a step by (E1)
    CONTINUED_INPUTS = False
    #: signal name -> description, where this FMU's differs from vga_fmu.fmi.units.SIGNALS
    DESCRIPTIONS: dict = {}
    #: slave attributes beyond the model state that belong to the FMU state
    STEP_STATE: tuple = ()
    #: largest communication step validated against the fine reference [s], or None for any;
    #: a longer step runs but logs one warning per instance (docs/model.md, "FMU semantics")
    H_VALIDATED: float | None = None
    #: place in the FMU registry (vga_fmu.fmi.models.FMU_MODULES: builds, contracts, docs/fmus.md), lower
    #: first, ties by name; the default puts an FMU that declares none after the others
    ORDER: int = 1000

    author = "vga-fmu"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        exit_guard.install()  # pythonfmu 0.7's release after free at process exit (exit_guard)
        _leave_host_path_alone(self.resources)
        st = compiled.status(__name__.split(".")[0])  # this bundle's package: vga_fmu or its private name
        self.log(f"{self.instance_name}: per-step code: {'compiled' if st['path'] == 'compiled' else 'pure Python'}"
                 f" ({st['reason']})", Status.ok, "logAll")
        self.modelName = type(self).__name__
        self.description = type(self).__doc__.strip().splitlines()[0]
        self._names: list[str] = []
        self._param_vrs: set[int] = set()
        self._fixed_vrs: set[int] = set()
        self._limits: list[tuple[str, float, float]] = []
        for row in self.interface():
            name = row["name"]
            setattr(self, name, row["start"] if row["start"] is not None else 0.0)
            var = (Boolean if row["type"] == "Boolean" else Real)(
                name, causality=_CAUSALITY[row["causality"]], variability=_VARIABILITY[row["variability"]],
                description=row["description"])
            self.register_variable(var)
            self._names.append(name)
            if row["causality"] == "parameter":
                self._param_vrs.add(var.value_reference)
                if row["variability"] == "fixed":
                    self._fixed_vrs.add(var.value_reference)
            if row["limits"] is not None and row["causality"] == "input":
                self._limits.append((name, float(row["limits"][0]), float(row["limits"][1])))
        self._input_names = tuple(n for n, _, _ in self.INPUTS)
        self._inputs_of = _getter(self._input_names)  # per step: one C call, not a generator
        self._step_state_of = _getter(self.STEP_STATE)
        self._limit_of = {self._names.index(r["name"]): tuple(map(float, r["limits"])) for r in self.interface()
                          if r["limits"] is not None}
        # value reference of every variable that is not a parameter -> its (min, max) or None (set_real)
        self._value_limit = {vr: self._limit_of.get(vr) for vr in range(len(self._names))
                             if vr not in self._param_vrs}
        lim = {n: (lo, hi) for n, lo, hi in self._limits}
        self._input_limits = tuple((n, lim[n]) for n in self._input_names if n in lim)
        self._step_params = tuple(n for n in self.PARAMETERS if n.startswith(STEP_PREFIX))
        self._h_max = math.inf  # the longest step within MAX_SUBSTEPS (set by _rebuild)
        self._h_passed = None  # the last step size that passed do_step's checks of the step size
        self._t_end = 0.0  # the end of the step being taken [s] (for messages)
        out = tuple(n for n, _ in self.OUTPUTS)
        self._output_names = out
        self._outputs_of = _getter(out)
        self._getters: dict = {}  # tuple of value references -> the getter of their values (get_real)
        self._setters: dict = {}  # tuple of value references -> set_real's fast path for them (_setter)
        self._last_outputs = self._outputs_of(self)  # the last valid (finite) outputs
        self._bad_output: str | None = None  # why the outputs at this point are not finite
        self._refused_state: str | None = None  # a refused fmi2SetFMUstate, reported by the next step
        self._inputs_ok = False  # the inputs passed _check_inputs (or set_real's checks) since they last changed
        self._fresh = False  # the outputs of the model state alone are those of the state now (compute_direct)
        self._continued = False  # a step ended and the host has set no input since
        self.model = None
        self._error: str | None = None
        self._warned_step = False  # the warning on a step beyond H_VALIDATED was logged
        self._initialized = False
        self._params_dirty = True
        self._dirty = True

    @classmethod
    def interface(cls) -> list[dict]:
        """The declared interface: one dict per variable, in value-reference order.

        Keys: name, type, causality, variability, unit, start, limits,
        description, and for outputs the inputs they depend on directly.
        """
        rows = []
        for name, start, limits in cls.INPUTS:
            unit, desc = SIGNALS[name][0], cls.DESCRIPTIONS.get(name, SIGNALS[name][1])
            if limits is None and name in INPUT_RANGES:
                limits = INPUT_RANGES[name][:2]
            rows.append(dict(name=name, type="Real", causality="input", variability="continuous",
                             unit=unit, start=float(start), limits=limits, description=desc))
        for name in cls.PARAMETERS:
            info = PARAMETERS[name]
            rows.append(dict(name=name, type="Real", causality="parameter",
                             variability="fixed" if name in cls.FIXED else "tunable",
                             unit=info.unit, start=float(info.value), limits=info.limits[:2],
                             description=f"{info.description} [{info.source}]"))
        for name, start, desc in cls.BOOLEANS:
            rows.append(dict(name=name, type="Boolean", causality="parameter",
                             variability="fixed" if name in cls.FIXED else "tunable",
                             unit=None, start=bool(start), limits=None, description=desc))
        for name, deps in cls.OUTPUTS:
            unit, desc = SIGNALS[name][0], cls.DESCRIPTIONS.get(name, SIGNALS[name][1])
            rows.append(dict(name=name, type="Real", causality="output", variability="continuous",
                             unit=unit, start=None, limits=None, description=desc, dependencies=tuple(deps)))
        return rows

    # --- to be provided by each FMU --------------------------------------------
    def make_model(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def compute_outputs(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def advance(self, h: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def compute_direct(self) -> None:
        """Set the outputs that depend directly on the inputs, the others being those of the model state
        now (see the module docstring); by default all of them, as :meth:`compute_outputs`."""
        self.compute_outputs()

    def inputs_now(self) -> tuple:
        """The input values that the outputs are evaluated with, in ``INPUTS`` order.

        The values the host set; but after a step of an FMU with
        ``CONTINUED_INPUTS``, until the host sets an input, the inputs as the
        FMU continued them to the end of that step (:meth:`InputExtrapolation.at_end
        <vga_fmu.coupling.InputExtrapolation.at_end>`), so that the outputs there
        are those of the internal trajectory (docs/model.md, "FMU semantics").
        """
        if self._continued:
            return self.model.inputs.at_end()
        return self._inputs_of(self)

    def params(self, *names) -> dict:
        """Current values of the named parameters, as keyword arguments."""
        return {n: getattr(self, n) for n in names}

    # --- model life cycle ------------------------------------------------------
    def warn_host(self, msg: str, category: type) -> None:
        """A warning the host shows by default: the FMI log (logStatusWarning) and, since pythonfmu 0.7
        forwards a log only with logging on and returns only OK or Discard from a step, and fmpy is
        silent on fmi2Warning, the host process's Python ``warnings`` (``category``, a UserWarning)."""
        self.log(msg, Status.warning, "logStatusWarning")
        name = type(self).__name__
        warnings.warn(msg if msg.startswith(name) else f"{name} {msg}", category, stacklevel=1)

    def _fail(self, msg: str) -> bool:
        self.log(msg, Status.error)
        return False

    def _rebuild(self, keep_state: bool = True) -> bool:
        """(Re)build the model from the parameters, keeping the states of the old one."""
        self._fresh = False
        try:
            for name in self.PARAMETERS:  # every parameter within its declared range, named if not
                check(name, getattr(self, name))
            model = self.make_model()
        except Exception as e:  # ValueError names the parameter; anything else must not reach the host
            self._error = f"invalid parameter: {e}" if isinstance(e, ValueError) else \
                f"the parameters give no model: {type(e).__name__}: {e}{self._changed()}"
            self._params_dirty = False
            return self._fail(f"{self.instance_name}: {self._error}")
        if keep_state and self.model is not None:
            model.set_state(self.model.get_state())
        self.model = model
        dts = [getattr(self, n) for n in self._step_params]
        self._h_max = MAX_SUBSTEPS * min(dts) if dts else math.inf
        self._h_passed = None
        self._good = model.get_state()
        self._error = None
        self._params_dirty = False
        self._dirty = True
        return True

    def _check_inputs(self) -> str | None:
        """Why the current inputs are refused, or None (a pass is cached until an input changes)."""
        if self._inputs_ok:
            return None
        for name in self._input_names:
            v = getattr(self, name)
            if not math.isfinite(v):
                return f"input {name} = {v} is not finite"
        for name, lo, hi in self._limits:
            v = getattr(self, name)
            if not lo <= v <= hi:
                return f"input {name} = {v} is outside its range [{lo}, {hi}]"
        self._inputs_ok = True
        return None

    def _refresh(self) -> None:
        if self._params_dirty:
            self._rebuild()
        if self.model is None or self._error is not None or self._check_inputs() is not None:
            return  # keep the last valid outputs
        fresh, self._fresh = self._fresh, False
        try:
            if fresh:  # only inputs changed since the last accepted outputs (module docstring)
                self.compute_direct()
            else:
                self.compute_outputs()
            values = self._outputs_of(self)
        except Exception as e:  # an exception in fmi2GetReal would be fmi2Fatal
            values = (math.nan,) * len(self._output_names)
            self._fail(f"{self.instance_name}: computing the outputs failed: {type(e).__name__}: {e}")
        self._dirty = False
        # a finite sum means every value is finite (inf and NaN propagate); an overflowing sum of
        # finite values is told apart by the per-value check
        if math.isfinite(sum(values)) or all(map(math.isfinite, values)):
            self._last_outputs = values
            self._bad_output = None
            self._fresh = True
            return
        bad = ", ".join(f"{n} = {v}" for n, v in zip(self._output_names, values) if not math.isfinite(v))
        for name, value in zip(self._output_names, self._last_outputs):
            setattr(self, name, value)
        self._bad_output = f"the outputs are not finite here ({bad})"
        self._fail(f"{self.instance_name}: {self._bad_output}: the last valid outputs are kept and the next "
                   "step is refused")

    def initial_state(self) -> list[str]:
        """Set the model's initial state from the start values, at fmi2ExitInitializationMode.

        The model as built starts from its own initial state; an FMU may
        override this (e.g. to start at equilibrium). Returns warnings to log.
        """
        return []

    def exit_initialization_mode(self):
        # as set_real: whatever happens here, the host sees fmi2OK (or fmi2Fatal for an exception);
        # an invalid parameter is logged here and refused at the next step
        self._initialized = True
        if self._rebuild(keep_state=False) and self._check_inputs() is None:
            try:
                for msg in self.initial_state():
                    self.log(f"{self.instance_name}: {msg}", Status.warning)
            except Exception as e:
                self._error = f"no initial state from these start values: {type(e).__name__}: {e}"
                self._fail(f"{self.instance_name}: {self._error}")
                return
            self._good = self.model.get_state()
            self._fresh = False
            self._dirty = True

    # --- FMI value access ------------------------------------------------------
    def set_real(self, vrs, values):
        # pythonfmu 0.7 reports fmi2OK for any return of this method and fmi2Fatal (the instance
        # released) for an exception: a refused value is logged here and refused at the next step
        spec = self._setters.get(tuple(vrs))
        if spec is None:
            spec = self._setter(vrs)
        if spec:  # all inputs with a range: every value within it (False for NaN) is the usual case
            names, lo, hi = spec
            if len(values) == len(names) and within(lo, values, hi):
                self.__dict__.update(zip(names, values))
                self._continued = False
                self._dirty = True
                return
        names = self._names
        value_limit = self._value_limit
        ok = self._inputs_ok  # stays True while every value set passes the checks of _check_inputs
        for vr, value in zip(vrs, values):
            if vr in value_limit:  # an input (or another variable that is not a parameter)
                self._continued = False
                lim = value_limit[vr]
                if lim is not None and lim[0] <= value <= lim[1]:  # finite and in range (False for NaN)
                    pass
                elif not math.isfinite(value):
                    ok = False
                    self._fail(f"{self.instance_name}: input {names[vr]} = {value} is not finite: the next "
                               "step is refused")
                elif lim is not None:
                    ok = False
                    self._fail(f"{self.instance_name}: input {names[vr]} = {value} is outside its range "
                               f"[{lim[0]}, {lim[1]}]: the next step is refused")
            else:
                if self._initialized and vr in self._fixed_vrs:
                    self._fail(f"{self.instance_name}: fixed parameter {names[vr]} cannot change after "
                               f"initialization: the write of {value} is ignored")
                    continue
                self._params_dirty = True
                lim = self._limit_of.get(vr)
                if lim is not None and not lim[0] <= value <= lim[1]:  # also NaN
                    self._fail(f"{self.instance_name}: parameter {names[vr]} = {value} is outside its range "
                               f"[{lim[0]}, {lim[1]}]: the next step is refused")
            setattr(self, names[vr], value)
        self._inputs_ok = ok
        self._dirty = True

    def _setter(self, vrs) -> tuple:
        """(names, minima, maxima) of the value references ``vrs`` if all are inputs with a range, else
        (): the fast path of :meth:`set_real`, kept per set of value references (a few per host)."""
        key = tuple(vrs)
        lims = [self._value_limit.get(vr) for vr in key]
        spec = ((tuple(self._names[vr] for vr in key), tuple(lo for lo, _ in lims), tuple(hi for _, hi in lims))
                if key and all(vr < len(self._names) and vr not in self._param_vrs for vr in key)
                and all(lim is not None for lim in lims) else ())
        if len(self._setters) < 64:
            self._setters[key] = spec
        return spec

    def set_boolean(self, vrs, values):
        for vr, value in zip(vrs, values):
            if self._initialized and vr in self._fixed_vrs:
                self._fail(f"{self.instance_name}: fixed parameter {self._names[vr]} cannot change after "
                           f"initialization: the write of {bool(value)} is ignored")
                continue
            setattr(self, self._names[vr], bool(value))
        self._params_dirty = True
        self._dirty = True

    def get_real(self, vrs):
        if self._dirty:
            self._refresh()
        key = tuple(vrs)
        get = self._getters.get(key)
        if get is None:  # one attrgetter per set of value references a host reads (a few per host)
            names = self._names
            get = _getter(tuple(names[vr] for vr in key))
            if len(self._getters) < 64:
                self._getters[key] = get
        return list(map(float, get(self)))

    # the same calls under their FMI 3.0 names (pythonfmu3: fmi3SetFloat64, fmi3GetFloat64;
    # vga_fmu.fmi.target), so that one class serves both targets
    set_float64, get_float64 = set_real, get_real

    # --- stepping --------------------------------------------------------------
    def _restore(self, kept) -> None:
        """Back to the last valid state (model and ``STEP_STATE``) after a failed step."""
        self._fresh = False
        if self.model is not None:
            self.model.set_state(self._good)
        for name, value in zip(self.STEP_STATE, kept):
            setattr(self, name, value)

    def _hold_if_absurd(self, ext, current_time, step_size) -> None:
        """Hold the inputs over this step if (E1) would continue one far outside its range.

        The continuation u_k + (u_k - u_{k-1}) / H_{k-1} * s amplifies the last change by
        H_k / H_{k-1}: after a very short step (1e-300 s) any change of an input would drive the
        model with an absurd value inside the next step (a quarter car at 1e294 m/s2). Only when
        H_k > H_{k-1} can the end value leave [min - span, max + span] (span = max - min); then this
        one step holds the inputs (zero-order hold), with a warning.
        """
        for name, (lo, hi) in self._input_limits:
            a, b = getattr(self, name), ext.u_last[self._input_names.index(name)]
            end = a + (a - b) / ext.h_last * step_size
            span = hi - lo
            if not lo - span <= end <= hi + span:
                ext.u_last = [float(getattr(self, n)) for n in self._input_names]  # zero slopes
                self.log(f"{self.instance_name}: input {name} continued linearly over the step of {step_size:g} s "
                         f"at t={current_time} from the last communication points (the last step was "
                         f"{ext.h_last:g} s long) would reach {end:g}, far outside its range [{lo}, {hi}]: "
                         "this step holds the inputs", Status.warning, "logStatusWarning")
                return

    def _changed(self) -> str:
        """The parameters set away from their defaults, the likely cause of a model that fails within
        the ranges (", with m_body = 5, k_s = 1e+07"), or ""."""
        changed = [f"{n} = {getattr(self, n):g}" for n in self.PARAMETERS
                   if getattr(self, n) != PARAMETERS[n].value]
        if not changed:
            return ""
        more = f" and {len(changed) - 6} more" if len(changed) > 6 else ""
        return f", with the parameters {', '.join(changed[:6])}{more} (the rest at their defaults)"

    def _outputs_at_end(self) -> str | None:
        """Compute the outputs at the end of a step; why they are not all finite, or None (then they are
        the last valid outputs and are not computed again until an input or parameter changes)."""
        try:
            self.compute_outputs()
            values = self._outputs_of(self)
        except Exception as e:
            return f"no outputs ({type(e).__name__}: {e})"
        if math.isfinite(sum(values)) or all(map(math.isfinite, values)):
            self._last_outputs = values
            self._bad_output = None
            self._dirty = False
            self._fresh = True
            return None
        return "non-finite outputs (" + ", ".join(f"{n} = {v}" for n, v in zip(self._output_names, values)
                                                  if not math.isfinite(v)) + ")"

    def do_step(self, current_time, step_size):
        self._t_end = current_time + step_size
        kept = self._step_state_of(self)
        try:
            if self._params_dirty:
                self._rebuild()
            if self._error is not None:
                return self._fail(f"{self.instance_name}: step at t={current_time} refused: {self._error}")
            if self._refused_state is not None:
                msg, self._refused_state = self._refused_state, None  # reported once
                return self._fail(f"{self.instance_name}: step at t={current_time} refused: {msg}")
            msg = None if self._inputs_ok else self._check_inputs()
            if msg is not None:
                return self._fail(f"{self.instance_name}: step at t={current_time} refused: {msg}")
            if self._bad_output is not None:
                if self._dirty:
                    self._refresh()  # an input changed since: the outputs may be finite again
                if self._bad_output is not None:
                    return self._fail(f"{self.instance_name}: step at t={current_time} refused: "
                                      f"{self._bad_output}")
            if step_size != self._h_passed:  # the same step size as the last step passed these
                if not (step_size > 0.0 and math.isfinite(step_size)):
                    return self._fail(f"{self.instance_name}: step size {step_size} must be positive and finite")
                if step_size > MAX_STEP:
                    return self._fail(f"{self.instance_name}: step of {step_size:g} s at t={current_time} refused: "
                                      f"longer than the longest communication step, {MAX_STEP:g} s")
                if step_size > self._h_max:
                    dts = ", ".join(f"{n} = {getattr(self, n):g} s" for n in self._step_params)
                    return self._fail(f"{self.instance_name}: step of {step_size:g} s at t={current_time} refused: "
                                      f"it would take more than {MAX_SUBSTEPS} internal substeps ({dts}); at most "
                                      f"{self._h_max:g} s per step with these parameters")
                if self.H_VALIDATED is not None and step_size > self.H_VALIDATED * (1.0 + 1e-9) \
                        and not self._warned_step:
                    self._warned_step = True
                    msg = (f"{self.instance_name}: communication step {step_size} s at t={current_time} is "
                           f"longer than the validated limit of {self.H_VALIDATED} s: results may be "
                           "inaccurate (docs/vehicle-integration.md, accuracy for long steps); warned once")
                    self.warn_host(msg, StepSizeWarning)
                self._h_passed = step_size
            if self.CONTINUED_INPUTS:
                ext = self.model.inputs
                if ext.u_last is not None and step_size > ext.h_last:  # (E1) amplifies the last change
                    self._hold_if_absurd(ext, current_time, step_size)
            self._fresh = False  # the state changes
            self.advance(step_size)
            after = self.model.get_state()
            if not (math.isfinite(sum(after)) or all(map(math.isfinite, after))):  # one sum when all is well
                self._restore(kept)
                return self._fail(f"{self.instance_name}: step at t={current_time} gave a non-finite "
                                  f"state{self._changed()}; state restored")
            continued = self._continued
            self._continued = self.CONTINUED_INPUTS
            why = self._outputs_at_end()
            if why is not None:  # refused in this step, not at the next one
                self._continued = continued
                self._restore(kept)
                for name, value in zip(self._output_names, self._last_outputs):
                    setattr(self, name, value)
                self._dirty = True
                return self._fail(f"{self.instance_name}: step at t={current_time} refused: it gave {why}"
                                  f"{self._changed()}; state restored")
            self._good = after  # the last valid state, restored if a later step fails
            return True
        except Exception as e:  # never let an exception reach the host (fmi2Fatal)
            self._restore(kept)
            return self._fail(f"{self.instance_name}: step at t={current_time} failed: "
                              f"{type(e).__name__}: {e}; state restored")

    # --- FMU state ---------------------------------------------------------------
    # pythonfmu 0.7 calls _fmu_state_from_bytes on the class and _set_fmu_state on the instance;
    # both report fmi2OK whatever they return and fmi2Fatal (the instance released) if they raise.
    # So a state that is not this FMU's is never raised on: deserialization marks it refused, and
    # fmi2SetFMUstate logs the refusal at error level, keeps the instance as it was and refuses
    # the next fmi2DoStep once (docs/model.md, "FMU semantics").
    def _get_fmu_state(self):
        return {
            "fmu": type(self).__name__,
            "format": STATE_FORMAT,
            "values": [getattr(self, n) for n in self._names],
            "model": self.model.get_state() if self.model is not None else None,
            "error": self._error,
            "initialized": self._initialized,
            "continued": self._continued,
            "step": [getattr(self, n) for n in self.STEP_STATE],
        }

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        return json.dumps(state).encode("utf-8")

    @classmethod
    def _fmu_state_from_bytes(cls, data: bytes):
        try:
            state = json.loads(bytes(data).decode("utf-8"))
        except (ValueError, TypeError) as e:  # not JSON (UnicodeDecodeError is a ValueError)
            return {"refused": f"the serialized FMU state is not one of this FMU's ({type(e).__name__}: {e})"}
        why = cls._foreign(state)
        return {"refused": why} if why else state

    @classmethod
    def _foreign(cls, state) -> str | None:
        """Why ``state`` is not an FMU state of this class (tag and format), or None."""
        if not isinstance(state, dict):
            return f"the FMU state is a {type(state).__name__}, not an FMU state of {cls.__name__}"
        if "refused" in state:
            return str(state["refused"])
        fmu, fmt = state.get("fmu"), state.get("format")
        if fmu != cls.__name__:
            return (f"the FMU state is one of {fmu!s}, not of {cls.__name__}" if fmu is not None
                    else f"the FMU state carries no FMU name: not one of {cls.__name__} (format {STATE_FORMAT})")
        if fmt != STATE_FORMAT:
            return f"the FMU state has format {fmt!s}; this {cls.__name__} reads format {STATE_FORMAT}"
        return None

    def _state_problem(self, state) -> str | None:
        """Why ``state`` cannot be set on this instance, or None."""
        why = self._foreign(state)
        if why:
            return why
        values, model = state.get("values"), state.get("model")
        if not isinstance(values, list) or len(values) != len(self._names):
            return f"the FMU state holds {len(values) if isinstance(values, list) else 'no'} variable values, " \
                   f"this FMU has {len(self._names)}"
        if model is not None and not isinstance(model, list):  # its length varies (vga_fmu.coupling)
            return "the FMU state's model state is not a list of numbers"
        if not isinstance(state.get("step", []), list) or len(state.get("step", [])) != len(self.STEP_STATE):
            return "the FMU state's step state does not fit this instance"
        return None

    def _set_fmu_state(self, state):
        why = self._state_problem(state)
        if why is not None:
            self._refused_state = f"fmi2SetFMUstate refused ({why}): the instance kept its state"
            self._fail(f"{self.instance_name}: {self._refused_state}; the next step is refused")
            return
        self._refused_state = None
        self._bad_output = None
        for name, value in zip(self._names, state["values"]):
            setattr(self, name, value)
        self._inputs_ok = False
        self._fresh = False
        self._continued = state.get("continued", False)
        self._initialized = state["initialized"]
        self.model = None
        if self._rebuild(keep_state=False) and state["model"] is not None:
            self.model.set_state(state["model"])
            self._good = self.model.get_state()
        for name, value in zip(self.STEP_STATE, state.get("step", ())):
            setattr(self, name, value)
        self._error = state["error"]
        self._params_dirty = False
        self._last_outputs = self._outputs_of(self)
        self._dirty = True
