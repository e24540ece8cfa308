"""One FMI 2.0 or 3.0 co-simulation instance through fmpy's low-level API, as the checks drive it.

Only ``fmpy.fmi2.FMU2Slave`` (and ``fmpy.fmi3.FMU3Slave`` for an FMI 3.0 FMU, behind
the same calls: :class:`_Fmi3Calls`) is used, so any implementation of a contract
is checked by what it does through the FMI calls, not by how it was built.

After a call returns ``fmi2Fatal`` the FMI standard allows no further call to any instance of
the FMU in that process (FMI 2.0, section 2.1.3; FMI 3.0 likewise): :class:`Instance` records it
on the :class:`FmuFile` (``fatal``, with the FMU's logged reason), makes no further call to that
instance (not even ``fmi2FreeInstance``) and refuses to instantiate the FMU again in the process
(:class:`FatalEarlier`). This is not only the standard's wording: pythonfmu 0.7 releases the
Python objects of an instance whose ``do_step`` raised once when it reports the exception and
again in ``fmi2FreeInstance`` (PySlaveInstance.cpp, ``handle_py_exception`` and the destructor both
call ``cleanPyObject``), which corrupts the interpreter's heap and kills the process at the next
instantiation. The checker runs the checks still to come in a fresh process
(:mod:`vga_fmu.contract.cli`).
"""

from __future__ import annotations

import math

from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

#: fmi2Status values
OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
_STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal")


def status_name(status: int, fmi: int = 2) -> str:
    """``fmi2Discard`` for 2 (``fmi3Discard`` for an FMI 3.0 FMU); the number for one FMI does not define."""
    try:
        return f"fmi{fmi}{_STATUS_NAMES[int(status)]}"
    except (IndexError, ValueError, TypeError):
        return f"status {status}"


class FatalEarlier(Exception):
    """The FMU returned fmi2Fatal earlier in this process: FMI allows no further call to it here."""


class _Guarded:
    """The fmpy slave ``inner`` whose calls record an fmi2Fatal (``on_fatal(function)``) before
    they raise, and refuse every call once one was fatal."""

    def __init__(self, inner, on_fatal, is_fatal):
        self._inner, self._on_fatal, self._is_fatal = inner, on_fatal, is_fatal

    def __getattr__(self, name):
        attr = getattr(self._inner, name)
        if not callable(attr):
            return attr

        def call(*args, **kw):
            if self._is_fatal():
                raise FatalEarlier(f"{name} not called: {self._is_fatal()}")
            try:
                return attr(*args, **kw)
            except Exception as e:
                if getattr(e, "status", None) == FATAL:
                    self._on_fatal(getattr(e, "function", name))
                raise
        self.__dict__[name] = call  # made once per instance and name
        return call


class Instance:
    """An instantiated, initialised FMU (``start``: values set in initialization mode).

    Log messages go to ``self.logs`` as ``(status, category, text)``; every
    instance has callbacks of its own (fmpy's default callbacks are one struct
    per process).
    """

    def __init__(self, fmu, name: str = "check", **start):
        if getattr(fmu, "fatal", None):
            raise FatalEarlier(f"not instantiated: {fmu.fatal}")
        self.fmu_info = fmu
        self.logs: list[tuple[int, str, str]] = []
        self.vr = fmu.vr
        self._freed = False
        self._t = None  # the time of the last fmi2DoStep

        def log(_env, _inst, status, category, msg):
            dec = (lambda b: b.decode("utf-8", "replace") if isinstance(b, bytes) else str(b))
            self.logs.append((int(status), dec(category), dec(msg)))

        if fmu.fmi == 3:
            self.fmu = _Fmi3Calls(fmu, name, lambda _env, status, category, msg: log(None, None, status, category, msg))
        else:
            self._callbacks = fmi2CallbackFunctions()
            self._logger = fmi2CallbackLoggerTYPE(log)  # kept alive as long as the instance
            self._callbacks.logger = self._logger
            self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
            self._callbacks.freeMemory = defaultCallbacks.freeMemory
            self.fmu = FMU2Slave(guid=fmu.md.guid, unzipDirectory=fmu.unzip_dir,
                                 modelIdentifier=fmu.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu = _Guarded(self.fmu, self._fatal, lambda: getattr(self.fmu_info, "fatal", None))
        if fmu.fmi != 3:  # an FMI 3.0 instance is instantiated by _Fmi3Calls
            self.fmu.instantiate(loggingOn=True, callbacks=self._callbacks)
        self.start = dict(start)
        self.initialize()

    def initialize(self):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in self.start.items():
            self.set(k, v)
        self.fmu.exitInitializationMode()

    def set(self, name, value):
        var = self.fmu_info.var[name]
        if var.type == "Boolean":
            self.fmu.setBoolean([var.valueReference], [bool(value)])
        else:
            self.fmu.setReal([var.valueReference], [float(value)])

    def set_inputs(self, names, values):
        if names:
            self.fmu.setReal([self.vr[n] for n in names], [float(v) for v in values])

    def get(self, names) -> list[float]:
        return list(self.fmu.getReal([self.vr[n] for n in names])) if names else []

    def step(self, t: float, h: float) -> int:
        """fmi2DoStep; the status (OK, WARNING, DISCARD, ERROR, FATAL) instead of an exception."""
        self._t = t
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        except FMICallException as e:
            return int(getattr(e, "status", ERROR))
        return OK

    def _fatal(self, function: str):
        """Record on the FMU that ``function`` returned fmi2Fatal here, with the FMU's last logged reason."""
        if not getattr(self.fmu_info, "fatal", None):
            fmi = getattr(self.fmu_info, "fmi", 2)
            why = self.reason()
            at = f" at t = {self._t:.6g} s" if "DoStep" in function and self._t is not None else ""
            self.fmu_info.fatal = f"{function}{at} returned {status_name(FATAL, fmi)}" + (f" ({why})" if why else "")
            from .. import fatal

            fatal.note(f"{getattr(self.fmu_info, 'path', '?')}: {self.fmu_info.fatal}")
        self._freed = True  # no further call, fmi2FreeInstance included: the process is not reused

    def reason(self) -> str:
        """The FMU's last error or fatal log message, on one line (empty if it logged none)."""
        for st, _c, m in reversed(self.logs):
            if st >= ERROR:
                return " | ".join(x.strip() for x in m.strip().splitlines() if x.strip())[:500]
        return ""

    def warnings(self) -> list[str]:
        return [m for st, _c, m in self.logs if st == WARNING]

    def free(self):
        """fmi2Terminate and fmi2FreeInstance; neither after an fmi2Fatal of the FMU in this process."""
        if getattr(self.fmu_info, "fatal", None):
            self._freed = True
        if not self._freed:
            self._freed = True
            try:
                self.fmu.terminate()
            finally:
                self.fmu.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()


def run(inst: Instance, inputs, outputs, signal, n: int, h: float, t0: float = 0.0):
    """Couple ``inst`` over ``n`` steps of ``h``: set the inputs ``signal(t)``, read the outputs,
    step. Returns ``(times, rows, problem)``: the outputs at each point, and the first refused
    step or non-finite output as text (None if there was none)."""
    times, rows = [], []
    for k in range(n):
        t = t0 + k * h
        inst.set_inputs(inputs, signal(t))
        row = inst.get(outputs)
        times.append(t)
        rows.append(row)
        bad = [f"{o} = {x}" for o, x in zip(outputs, row) if not math.isfinite(x)]
        if bad:
            return times, rows, f"{', '.join(bad)} at t = {t:.6g} s"
        status = inst.step(t, h)
        if status > WARNING:
            fmi = getattr(inst.fmu_info, "fmi", 2)
            why = inst.reason() if status >= ERROR else ""
            return times, rows, (f"fmi{fmi}DoStep at t = {t:.6g} s returned {status_name(status, fmi)}"
                                 + (f": {why}" if why else ""))
    t = t0 + n * h
    row = inst.get(outputs)
    times.append(t)
    rows.append(row)
    bad = [f"{o} = {x}" for o, x in zip(outputs, row) if not math.isfinite(x)]
    return times, rows, (f"{', '.join(bad)} at t = {t:.6g} s" if bad else None)


class _Fmi3Calls:
    """``fmpy.fmi3.FMU3Slave`` behind the FMI 2.0 calls the checks make (setupExperiment,
    setReal/getReal, doStep, the FMU-state functions, reset): an FMI 3.0 build of a contract
    is checked by the same functions. A discarded fmi3DoStep raises as fmpy's fmi2 wrapper does."""

    def __init__(self, fmu, name, log):
        from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback

        self._fmu = FMU3Slave(guid=fmu.md.guid, unzipDirectory=fmu.unzip_dir,
                              modelIdentifier=fmu.md.coSimulation.modelIdentifier, instanceName=name)
        self._log = fmi3LogMessageCallback(log)  # one callback per instance: it gets no instance name
        self._fmu.instantiate(loggingOn=True, logMessage=self._log)
        self._start = 0.0

    def setupExperiment(self, startTime=0.0):
        self._start = startTime  # FMI 3.0 takes the start time at enterInitializationMode

    def enterInitializationMode(self):
        self._fmu.enterInitializationMode(startTime=self._start)

    def exitInitializationMode(self):
        self._fmu.exitInitializationMode()

    def setReal(self, vrs, values):
        self._fmu.setFloat64(vrs, values)

    def getReal(self, vrs):
        return self._fmu.getFloat64(vrs)

    def setBoolean(self, vrs, values):
        self._fmu.setBoolean(vrs, values)

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        self._fmu.doStep(currentCommunicationPoint, communicationStepSize)

    def getFMUstate(self):
        return self._fmu.getFMUState()

    def setFMUstate(self, state):
        self._fmu.setFMUState(state)

    def freeFMUstate(self, state):
        self._fmu.freeFMUState(state)

    def serializeFMUstate(self, state):
        return self._fmu.serializeFMUState(state)

    def deSerializeFMUstate(self, blob):
        return self._fmu.deserializeFMUState(blob)

    def reset(self):
        self._fmu.reset()

    def terminate(self):
        self._fmu.terminate()

    def freeInstance(self):
        self._fmu.freeInstance()


class NotCheckable(Exception):
    """The file cannot be checked at all (not an FMU, not FMI 2.0/3.0 co-simulation, no contract)."""


class FmuFile:
    """An FMU file opened for checking: its model description, extracted once.

    Raises :class:`NotCheckable` if ``path`` is not an FMI 2.0 or 3.0 co-simulation FMU. FMI 3.0
    variables are read in FMI 2.0 terms (``Float64`` as ``Real``; the independent ``time``, which
    FMI 3.0 requires, is left out), so one contract holds both builds.
    """

    def __init__(self, path):
        import os
        import zipfile

        from fmpy import read_model_description

        from ..fmi.archive import ArchiveError, check_archive

        self.path = str(path)
        #: what returned fmi2Fatal in this process (text), or None: see the module docstring
        self.fatal: str | None = None
        self._unzip_dir = None
        self._extracted = None
        if not os.path.lexists(self.path):
            raise NotCheckable(f"{self.path}: no such file")
        try:
            check_archive(self.path)  # the master's archive check, before anything reads the FMU
        except ArchiveError as e:
            raise NotCheckable(str(e)) from None
        try:
            self.md = read_model_description(self.path, validate=False)
        except Exception as e:  # fmpy raises several types for a broken model description
            raise NotCheckable(f"{self.path}: no readable modelDescription.xml ({type(e).__name__}: {e})")
        if self.md.fmiVersion not in ("2.0", "3.0") or self.md.coSimulation is None:
            raise NotCheckable(f"{self.path}: not an FMI 2.0 or 3.0 co-simulation FMU (fmiVersion "
                               f"{self.md.fmiVersion}, co-simulation {'yes' if self.md.coSimulation else 'no'})")
        self.fmi = int(self.md.fmiVersion[0])
        with zipfile.ZipFile(self.path) as z:
            self.xml = z.read("modelDescription.xml")
        if self.fmi == 3:
            for v in self.md.modelVariables:
                if v.type == "Float64":
                    v.type = "Real"
            self.md.modelVariables = [v for v in self.md.modelVariables if v.causality != "independent"]
        self.var = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    @property
    def unzip_dir(self) -> str:
        """The FMU unpacked by the master's safe extraction into a folder it can be loaded from
        (:func:`vga_fmu.cosim.backends.extracted`: whatever TMPDIR holds), removed by :meth:`close`."""
        if self._unzip_dir is None:
            from ..cosim.backends import extracted

            ctx = extracted(self.path)
            self._unzip_dir = ctx.__enter__()
            self._extracted = ctx
        return self._unzip_dir

    def close(self):
        if self._extracted is not None:
            ctx, self._extracted, self._unzip_dir = self._extracted, None, None
            ctx.__exit__(None, None, None)

    def start(self, name):
        """The start value the FMU declares for ``name`` (float or bool), or None."""
        v = self.var[name]
        if v.start is None:
            return None
        if v.type == "Boolean":
            return str(v.start).lower() in ("true", "1")
        return float(v.start)
