"""The two ways a component is run: through FMI (``fmu``) or in-process (``direct``).

Both implement the master's component interface, :class:`vga_fmu.cosim.component.Component`
(its docstring: the buffer, the calls per step); the FMI 2.0 component here and the
FMI 3.0 one (:class:`vga_fmu.cosim.fmi3.Fmu3Component`) share the FMI call code of
:class:`FmiComponent`. This module also holds where FMUs are extracted to
(:func:`extraction_root`, :func:`extracted`).

``fmu`` backend: fmpy's :class:`~fmpy.fmi2.FMU2Slave` (FMI 3.0: ``FMU3Slave``), with the low-level
``fmi2SetReal`` / ``fmi2GetReal`` / ``fmi2DoStep`` called on ctypes arrays
built once (no per-step allocation). Every instance is created with a logger
callback and logging on, so the FMU's own messages are captured; a call that
returns discard, error or fatal (fmpy raises ``FMICallException``) stops the
run with a :class:`CosimError` naming component, time, call and those messages.

``direct`` backend: the same slave classes that the contract FMUs are built
from (:func:`vga_fmu.fmi.models.slave_class`), instantiated in this process and
called through the same ``set_real`` / ``get_real`` / ``do_step`` methods that
pythonfmu calls inside an FMU: the same library objects (Kinematics, Drive,
controllers) with the same checks and messages, without the FMI C layer, the
ctypes marshalling and the FMU archive. Contract components only.
"""

from __future__ import annotations

import ctypes
import os
import shutil
from abc import abstractmethod
from collections import deque
from contextlib import contextmanager
from pathlib import Path

from fmpy.fmi1 import FMICallException

from .component import Component, CosimError, SetupError


# --- fmu backend -----------------------------------------------------------------

#: instance name -> deque of that instance's log messages (see _callbacks)
_LOGS: dict = {}
_CALLBACKS = None


def _log_message(env, instance, status, category, message) -> None:
    name = instance.decode("utf-8", "replace") if instance else ""
    text = message.decode("utf-8", "replace") if message else ""
    q = _LOGS.get(name)
    if q is not None:
        q.append(text)


def _callbacks():
    """The one FMI callback struct of this process, its logger registered with fmpy's proxy anew.

    fmpy's native logger proxy (which formats the variadic message) keeps a
    single global pointer to the Python logger, so every instance must share
    one logger; it files each message under the instance name (the component
    name). One run at a time per process. The pointer is the last logger
    registered in the process: ``fmpy.simulate_fmu(logger=f)`` registers one made
    for that call and frees it on return, and an FMU that logged through it
    afterwards would end the process. So each call (each component opened)
    registers this process's logger again, from the thunk kept here.
    """
    global _CALLBACKS
    if _CALLBACKS is None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

        cb = fmi2CallbackFunctions()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _CALLBACKS = (cb, fmi2CallbackLoggerTYPE(_log_message))
    cb, thunk = _CALLBACKS
    cb.logger = thunk  # the proxy reads the Python logger from here and puts itself in its place
    try:
        from ctypes import byref

        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(cb))
    except Exception:  # pragma: no cover - fmpy without its logging proxy
        pass
    return cb


#: extracted FMUs go to TMPDIR/vga-fmu-fmu-<host>-<pid>-<random>/ (removed on close; after a kill, by the
#: next run on that host)
_EXTRACT_PREFIX = "vga-fmu-fmu-"


def _host() -> str:
    import re
    import socket

    return re.sub(r"[^A-Za-z0-9_.]", "_", socket.gethostname())[:64] or "host"


def loadable_path(path: str | Path) -> bool:
    """Whether a pythonfmu 0.7 FMU extracted into folder ``path`` can find its own resources.

    The host hands the FMU its resources folder as a ``file:`` URI (fmpy: ``Path.as_uri()``, which
    percent-encodes every byte but ASCII letters, digits and ``-._~/``). pythonfmu 0.7's
    ``fmi2Instantiate`` decodes only ``%20`` (src/pythonfmu/fmi2.cpp), so from any other escape (an
    accented letter, ``%``, ``+``, ...) it looks for its script in a folder that does not exist and then
    calls a null class pointer: the host process dies with SIGSEGV (docs/vehicle-integration.md,
    "Temporary folders"). A folder is loadable when its URI holds no escape but ``%20``.
    """
    uri = Path(os.path.abspath(path), "resources").as_uri()
    return "%" not in uri.replace("%20", "")


def _extraction_candidates() -> list[str]:
    """Folders to extract FMUs into, in order: Python's temporary folder, then the system's own."""
    import tempfile

    out = [tempfile.gettempdir()]
    if os.name == "nt":
        out += [os.path.join(os.environ.get("SystemRoot", r"C:\Windows"), "Temp"), r"C:\TEMP", r"C:\TMP"]
    else:
        out += ["/tmp", "/var/tmp", "/usr/tmp"]
    return out


_EXTRACTION_ROOT: tuple[str, str] | None = None  # (temporary folder, the root chosen for it)


def extraction_root() -> str:
    """The folder extracted FMUs go into: the first of :func:`_extraction_candidates` that is a writable
    folder pythonfmu FMUs can be loaded from (:func:`loadable_path`).

    Raises
    ------
    CosimError
        when there is none, naming the temporary folder and what to set.
    """
    global _EXTRACTION_ROOT
    candidates = _extraction_candidates()
    cached = _EXTRACTION_ROOT
    if cached is not None and cached[0] == candidates[0] and os.path.isdir(cached[1]):
        return cached[1]  # (asked for each FMU: the checks once per temporary folder)
    for c in candidates:
        if os.path.isdir(c) and os.access(c, os.W_OK | os.X_OK) and loadable_path(c):
            _EXTRACTION_ROOT = (candidates[0], c)
            return c
    var = "TEMP" if os.name == "nt" else "TMPDIR"
    raise SetupError(f"no folder to extract the FMUs into: the temporary folder "
                     f"{candidates[0]} has a character that pythonfmu FMUs cannot be loaded from (only ASCII "
                     "letters, digits, spaces and - . _ ~ work: pythonfmu 0.7 decodes no other escape in its "
                     f"resource URI), and none of {', '.join(candidates[1:])} is a writable folder; set {var} to "
                     "a writable folder with such a path")


def _extraction_dir() -> str:
    import tempfile

    return tempfile.mkdtemp(prefix=f"{_EXTRACT_PREFIX}{_host()}-{os.getpid()}-", dir=extraction_root())


@contextmanager
def extracted(fmu_path: str | Path):
    """The FMU ``fmu_path`` extracted into a fresh folder under :func:`extraction_root`, removed afterwards.

    For hosts that take an extracted FMU (``fmpy.simulate_fmu(folder, ...)``): pythonfmu FMUs load
    from there whatever TMPDIR holds.
    """
    from ..fmi.archive import extract

    folder = _extraction_dir()
    try:
        extract(fmu_path, folder)
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def clean_stale_extractions() -> list:
    """Remove the extracted-FMU folders that killed runs of this tool left in TMPDIR; the paths removed.

    Only folders named ``vga-fmu-fmu-<this host>-<pid>-*``, owned by this user, whose pid no longer runs.
    """
    import re

    from .outdir import pid_alive

    pat = re.compile(rf"^{re.escape(_EXTRACT_PREFIX + _host())}-(\d+)-[A-Za-z0-9_]+$")
    removed = []
    try:
        root = Path(extraction_root())
    except SetupError:
        return removed
    try:
        entries = list(root.iterdir())
    except OSError:
        return removed
    for p in entries:
        m = pat.match(p.name)
        if not m or p.is_symlink() or not p.is_dir():
            continue
        try:
            if p.stat().st_uid != os.getuid() or pid_alive(int(m.group(1))):
                continue
        except OSError:
            continue
        shutil.rmtree(p, ignore_errors=True)
        removed.append(p)
    return removed


_double = ctypes.c_double


def _bare(fn):
    """The C function behind fmpy's ctypes function ``fn``, without the argument types fmpy declares.

    A call then passes its arguments as they are, converting none (about 0.8 us less per call here
    than with the declared types; 13 of the VGA car's 19 calls per step are get or set). So every
    argument must already be a ctypes object of the C parameter's type (``c_void_p``, arrays,
    ``c_size_t``, ``c_double``), or a small int where the parameter is a C int (``fmi2Boolean``).
    Returns the status as an int."""
    bare = type(fn)(ctypes.cast(fn, ctypes.c_void_p).value)
    bare.restype = ctypes.c_int
    return bare


#: instances that returned fmi2Fatal: kept (not freed) so that nothing they still hold is released
_FATAL_KEPT: list = []


class FmiComponent(Component):
    """What the FMI 2.0 and FMI 3.0 components share: the archive checks and extraction, the status
    checks and messages, the release after what a call returned, and the hot paths over fmpy's raw
    ctypes functions on arrays built once (no per-step allocation). A version gives :meth:`open`,
    :meth:`set_values` and :meth:`raw_calls`, and the names of its three step calls."""

    backend = "fmu"
    #: the FMI functions the step calls report (the raw calls of :meth:`raw_calls`)
    SET, GET, STEP = "fmi2SetReal", "fmi2GetReal", "fmi2DoStep"

    def __init__(self, name, model, iface, parameters, path: str | Path):
        super().__init__(name, model, iface, parameters)
        self.path = str(path)
        self.fmu = None
        self.unzipdir = None
        self.messages: deque = deque(maxlen=20)
        self._initialized = False
        self.worst = 0  # the worst status a call returned (0 ok ... 4 fatal): what close() may still call

    @abstractmethod
    def set_values(self, params: dict) -> None:
        """Set the variables ``params`` (name -> value) through the FMU, each by its type."""

    @abstractmethod
    def raw_calls(self, raw):
        """(set, get, doStep) of fmpy's raw function table ``raw``, called as ``(c, vrs, n, values)``
        and ``(c, t, h, noSetPrior)``, returning the FMI status."""

    # -- life cycle
    def instantiate(self, fmu, what: str, **kwargs) -> None:
        """``fmu.instantiate(**kwargs)`` as this component's instance (``self.fmu``); a failure
        frees the library and raises :class:`CosimError` naming ``what`` and the FMU's messages."""
        self.fmu = fmu
        try:
            fmu.instantiate(**kwargs)
        except Exception as e:
            self.fmu = None
            fmu.freeLibrary()
            raise CosimError(self.name, None, f"instantiating {what} failed ({e})", list(self.messages)) from None

    def initialize(self, *steps) -> None:
        """The start parameters, then each ``(call name, function, *args)`` of the initialisation."""
        self.call(None, "setting the start parameters", self.set_values, self.parameters)
        for what, fn, *args in steps:
            self.call(None, what, fn, *args)
        self._initialized = True

    def unpack(self):
        """Check the archive, read its model description (value references, types; the contract's
        variables present) and extract it safely into a loadable folder: the same for FMI 2.0 and
        3.0. Returns the model description."""
        from fmpy import read_model_description

        from ..fmi.archive import ArchiveError, check_archive, extract

        try:
            check_archive(self.path)  # before fmpy reads anything of it
        except ArchiveError as e:
            raise CosimError(self.name, None, str(e)) from None
        md = read_model_description(self.path, validate=False)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        if self.iface.contract:
            missing = [n for n in self.iface.variables if n not in self.vr]
            if missing:
                raise CosimError(self.name, None, f"{self.path} does not match the contract of "
                                 f"{self.model} (missing {', '.join(missing)}); rebuild it")
        self.unzipdir = _extraction_dir()  # set first: close() removes it even if extracting fails
        try:
            extract(self.path, self.unzipdir)
        except (ArchiveError, OSError) as e:
            raise CosimError(self.name, None, f"extracting {self.path} failed: {e}") from None
        return md

    def call(self, t, what, fn, *args):
        try:
            return fn(*args)
        except FMICallException as e:
            raise self._fail(t, e, f"{what}: ") from None

    def _fail(self, t, e, what: str = "") -> CosimError:
        status = int(getattr(e, "status", 0))
        self.worst = max(self.worst, status)
        err = CosimError(self.name, t, f"{what}{e}", list(self.messages))
        if status >= 4:  # fatal: no call to it again, and the process ends without finalization
            from .. import fatal

            fatal.note(f"{self.path}: {err}")
        return err

    def close(self) -> None:
        """End the instance as the FMI standard allows after what it returned: terminate and free it;
        after an error status only free it (terminate is not allowed in the error state); after
        fatal call nothing (no function may be called again): the instance and its library stay
        loaded until the process ends, and the extracted files are removed all the same."""
        fmu, self.fmu = self.fmu, None
        try:
            if fmu is not None and self.worst < 4:
                if self._initialized and self.worst < 3:
                    try:
                        fmu.terminate()
                    except Exception:
                        pass  # a failed FMU may refuse to terminate; free it all the same
                fmu.freeInstance()
            elif fmu is not None:
                _FATAL_KEPT.append(fmu)  # never freed: its callbacks stay valid for the process
        finally:
            self._initialized = False
            if _LOGS.get(self.name) is self.messages:
                del _LOGS[self.name]
            if self.unzipdir is not None:
                shutil.rmtree(self.unzipdir, ignore_errors=True)
                self.unzipdir = None

    # -- stepping
    def prepare(self):
        from fmpy.fmi2 import fmi2Real, fmi2ValueReference

        f = self.fmu
        self._c = ctypes.c_void_p(f.component)  # fmpy keeps it as an int: a C int when passed bare
        # fmpy's raw ctypes functions (not its Python wrappers around them: a logging hook and a
        # status check per call, about 2 us each on this machine), as :meth:`raw_calls` gives them;
        # the status is checked here. Their arguments are ctypes objects built once (the counts as
        # c_size_t), so that a call converts nothing.
        self._setReal, self._getReal, self._doStep = self.raw_calls(f._functions)
        ni = len(self.in_names)
        self.ivr = (fmi2ValueReference * ni)(*[self.vr[n] for n in self.in_names])
        self.ival = (fmi2Real * ni)()
        self.ni, self._ni = ni, ctypes.c_size_t(ni)
        outs = [self.vr[n] for n in self.out_names]
        self.ovr_all = (fmi2ValueReference * len(outs))(*outs)
        self.oval_all = (fmi2Real * len(outs))()
        self._n_out = ctypes.c_size_t(self.n_out)
        self.ovr_pre = (fmi2ValueReference * self.n_pre)(*outs[:self.n_pre])
        self.oval_pre = (fmi2Real * self.n_pre)()
        self._n_pre = ctypes.c_size_t(self.n_pre)
        rest = outs[self.n_pre:]
        self.ovr_post = (fmi2ValueReference * len(rest))(*rest)
        self.oval_post = (fmi2Real * len(rest))()
        self.n_post = len(rest)
        # what exchange() gets: everything, unless read_pre() already took the first n_pre
        if self.n_pre:
            self.gvr, self.gval, self.n_get = self.ovr_post, self.oval_post, self.n_post
        else:
            self.gvr, self.gval, self.n_get = self.ovr_all, self.oval_all, self.n_out
        self._n_get = ctypes.c_size_t(self.n_get)
        self.g0, self.g1 = self.out0 + self.n_out - self.n_get, self.out0 + self.n_out
        self.inputs_view = self.ival

    def _bad(self, t, name, status) -> CosimError:
        return self._fail(t, FMICallException(function=name, status=status))

    def read_all(self) -> None:
        r = self._getReal(self._c, self.ovr_all, self._n_out, self.oval_all)
        if r > 1:  # above fmi2Warning
            raise self._bad(0.0, self.GET, r)
        self.buf[self.out0:self.out0 + self.n_out] = self.oval_all[:]  # [:]: a list in one C call

    def read_pre(self, t) -> None:
        r = self._getReal(self._c, self.ovr_pre, self._n_pre, self.oval_pre)
        if r > 1:
            raise self._bad(t, self.GET, r)
        self.buf[self.out0:self.out0 + self.n_pre] = self.oval_pre[:]

    def exchange(self, t) -> None:
        """Set all inputs (already gathered) and get the outputs owed at t, in one call each."""
        if self.ni:
            r = self._setReal(self._c, self.ivr, self._ni, self.ival)
            if r > 1:
                raise self._bad(t, self.SET, r)
        if self.n_get:
            r = self._getReal(self._c, self.gvr, self._n_get, self.gval)
            if r > 1:
                raise self._bad(t, self.GET, r)
            self.buf[self.g0:self.g1] = self.gval[:]

    def set_inputs(self, t) -> None:
        """Set all inputs (already gathered), in one call; get nothing."""
        if self.ni:
            r = self._setReal(self._c, self.ivr, self._ni, self.ival)
            if r > 1:
                raise self._bad(t, self.SET, r)

    def gs_step(self, t, h) -> None:
        """Gauss-Seidel hot path: gather, set, get, doStep (one call each)."""
        buf, c = self.buf, self._c
        if self.ni:
            iv = self.ival
            iv[:] = self.take(buf)
            r = self._setReal(c, self.ivr, self._ni, iv)
            if r > 1:
                raise self._bad(t, self.SET, r)
        if self.n_get:
            r = self._getReal(c, self.gvr, self._n_get, self.gval)
            if r > 1:
                raise self._bad(t, self.GET, r)
            buf[self.g0:self.g1] = self.gval[:]
        r = self._doStep(c, _double(t), _double(h), 1)
        if r > 1:
            raise self._bad(t, self.STEP, r)

    def do_step(self, t, h) -> None:
        r = self._doStep(self._c, _double(t), _double(h), 1)
        if r > 1:
            raise self._bad(t, self.STEP, r)

    def set_parameter(self, name, value, t) -> None:
        self.call(t, f"setting parameter {name}", self.set_values, {name: value})


class FmuComponent(FmiComponent):
    """One FMI 2.0 co-simulation instance through fmpy's :class:`~fmpy.fmi2.FMU2Slave`: the low-level
    ``fmi2SetReal`` / ``fmi2GetReal`` / ``fmi2DoStep`` on ctypes arrays. Every instance is created
    with the process's one logger callback and logging on, so the FMU's own messages are captured;
    a call that returns discard, error or fatal stops the run with a :class:`CosimError` naming
    component, time, call and those messages."""

    def open(self, stop_time: float) -> None:
        from fmpy.fmi2 import FMU2Slave

        md = self.unpack()
        cb = _callbacks()
        _LOGS[self.name] = self.messages  # the FMU's messages, by instance name
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=self.name)
        self.instantiate(fmu, self.model, callbacks=cb, loggingOn=True)
        self.initialize(("setupExperiment", fmu.setupExperiment, None, 0.0, stop_time),
                        ("enterInitializationMode", fmu.enterInitializationMode),
                        ("exitInitializationMode", fmu.exitInitializationMode))

    def set_values(self, params: dict) -> None:
        for name, value in params.items():
            vr, typ = [self.vr[name]], self.types[name]
            if typ == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            elif typ == "Integer":
                self.fmu.setInteger(vr, [int(value)])
            else:
                self.fmu.setReal(vr, [float(value)])

    def raw_calls(self, raw):
        """(set, get, doStep) called as ``(c, vrs, n, values)`` and ``(c, t, h, noSetPrior)``: the
        FMU's own fmi2SetReal, fmi2GetReal and fmi2DoStep without ctypes' argument conversion (see
        :func:`_bare`)."""
        return _bare(raw["fmi2SetReal"]), _bare(raw["fmi2GetReal"]), _bare(raw["fmi2DoStep"])


# --- direct backend --------------------------------------------------------------

class DirectComponent(Component):
    """A contract component's slave class run in this process (see the module docstring)."""

    backend = "direct"

    def __init__(self, name, model, iface, parameters):
        super().__init__(name, model, iface, parameters)
        self.slave = None

    def _messages(self) -> list[str]:
        q = self.slave._get_log_queue() if self.slave is not None else []
        msgs = [m.msg for m in q]
        q.clear()
        return msgs

    def open(self, stop_time: float) -> None:
        from ..fmi.build import slave_class

        sl = slave_class(self.model)(instance_name=self.name, resources=None)
        self.slave = sl
        self.vr = {v.name: vr for vr, v in sl.vars.items()}
        self.types = {v.name: type(v).__name__ for v in sl.vars.values()}
        self._set_parameters(self.parameters)
        sl.setup_experiment(0.0, stop_time, None)
        sl.enter_initialization_mode()
        sl.exit_initialization_mode()

    def _set_parameters(self, params):
        for name, value in params.items():
            vr = [self.vr[name]]
            if self.types[name] == "Boolean":
                self.slave.set_boolean(vr, [bool(value)])
            elif self.types[name] == "Integer":
                self.slave.set_integer(vr, [int(value)])
            else:
                self.slave.set_real(vr, [float(value)])

    def close(self) -> None:
        if self.slave is not None:
            try:
                self.slave.terminate()
            finally:
                self.slave = None

    def prepare(self):
        sl = self.slave
        self._set_real, self._get_real, self._do_step = sl.set_real, sl.get_real, sl.do_step
        self.ni = len(self.in_names)
        self.ivr = [self.vr[n] for n in self.in_names]
        self.ival = [0.0] * self.ni
        outs = [self.vr[n] for n in self.out_names]
        self.ovr_all, self.ovr_pre, self.ovr_post = outs, outs[:self.n_pre], outs[self.n_pre:]
        self.n_post = len(self.ovr_post)
        self.gvr = self.ovr_post if self.n_pre else outs
        self.n_get = len(self.gvr)
        self.g0, self.g1 = self.out0 + self.n_out - self.n_get, self.out0 + self.n_out
        self.inputs_view = self.ival

    def read_all(self) -> None:
        self.buf[self.out0:self.out0 + self.n_out] = self._get_real(self.ovr_all)

    def read_pre(self, t) -> None:
        self.buf[self.out0:self.out0 + self.n_pre] = self._get_real(self.ovr_pre)

    def exchange(self, t) -> None:
        if self.ni:
            self._set_real(self.ivr, self.ival)
        if self.n_get:
            self.buf[self.g0:self.g1] = self._get_real(self.gvr)

    def set_inputs(self, t) -> None:
        if self.ni:
            self._set_real(self.ivr, self.ival)

    def gs_step(self, t, h) -> None:
        buf = self.buf
        if self.ni:
            iv = self.ival
            iv[:] = self.take(buf)
            self._set_real(self.ivr, iv)
        if self.n_get:
            buf[self.g0:self.g1] = self._get_real(self.gvr)
        if not self._do_step(t, h):
            raise CosimError(self.name, t, "doStep refused (the FMU would return discard)",
                             self._messages())

    def do_step(self, t, h) -> None:
        if not self._do_step(t, h):
            raise CosimError(self.name, t, "doStep refused (the FMU would return discard)",
                             self._messages())

    def set_parameter(self, name, value, t) -> None:
        self._set_parameters({name: value})
