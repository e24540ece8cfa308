"""The component layer of the master: its errors and the interface every component implements.

:class:`Component` is what :mod:`vga_fmu.cosim.algorithm` (and the run around it, the
parameter events) calls on each scenario component; three classes implement it as
peers: the FMI 2.0 and FMI 3.0 FMUs through fmpy
(:class:`vga_fmu.cosim.backends.FmuComponent`, :class:`vga_fmu.cosim.fmi3.Fmu3Component`,
which share the FMI call code of :class:`vga_fmu.cosim.backends.FmiComponent`) and the
slave class in this process (:class:`vga_fmu.cosim.backends.DirectComponent`). Which one
runs a component, and building or finding its FMU, is the run's step
(:mod:`vga_fmu.cosim.locate`), not a component's.

The master's values live in one buffer ``buf`` (a list of floats) that
:meth:`Component.bind` wires each component to: input ``j`` is read from
``buf[in_src[j]]``, output ``i`` of ``out_names`` is written to ``buf[out0 + i]``;
the first ``n_pre`` outputs (no direct feedthrough) are read by :meth:`~Component.read_pre`
before the inputs are set, the rest by :meth:`~Component.exchange`. Per step a component
makes one set call (all its inputs) and one get call (all outputs it owes), plus one more
get for the outputs without feedthrough when a component earlier in the order needs them.

A call that fails raises :class:`CosimError` naming the component, the time, the call and
the FMU's own logged messages; a run that cannot start raises :class:`SetupError`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from operator import itemgetter

from .interface import Interface


def _taker(src):
    """buf -> (buf[src[0]], buf[src[1]], ...) as one C call (operator.itemgetter, which returns a bare
    value for one index), or None for no index."""
    if not src:
        return None
    if len(src) == 1:
        return lambda buf, _s=src[0]: (buf[_s],)
    return itemgetter(*src)


class CosimError(RuntimeError):
    """A run that stopped: names the component, the time and the FMU's own reason."""

    def __init__(self, component: str, time: float | None, what: str, log=()):
        self.component, self.time, self.what = component, time, what
        self.log = list(log)
        at = f" at t = {time:.9g} s" if time is not None else ""
        reason = " | ".join(self.log) if self.log else "(the FMU logged no reason)"
        super().__init__(f"component {component}{at}: {what.rstrip('.')}; FMU log: {reason}")


class SetupError(CosimError):
    """A run that could not start (no FMU loaded yet): the message names the folder and what to do."""

    def __init__(self, what: str):
        RuntimeError.__init__(self, what)
        self.component, self.time, self.what, self.log = None, None, what, []


class Component(ABC):
    """One scenario component as the master runs it (see the module docstring).

    Life cycle: :meth:`open`, :meth:`bind`, then per step the calls of the chosen
    algorithm, and :meth:`close` (always, also after an error). ``t`` is the time of the
    step's start, ``h`` its length; a failing call raises :class:`CosimError`.

    Attributes
    ----------
    name, model : str
        The component's name in the scenario and its contract name (or FMU path).
    iface : Interface
        Its variables (causality, feedthrough).
    parameters : dict
        The start parameters :meth:`open` sets.
    in_names, out_names : tuple
        After :meth:`bind`: the inputs it reads and the outputs it delivers, in buffer order.
    inputs_view : sequence
        After :meth:`bind`: the gathered input values, by position in ``in_names`` (the
        recorder reads recorded inputs from it).
    """

    #: the scenario backend that runs this class: "fmu" or "direct"
    backend: str = ""

    def __init__(self, name: str, model: str, iface: Interface, parameters: dict):
        self.name, self.model, self.iface = name, model, iface
        self.parameters = dict(parameters)
        self.in_names: tuple = ()
        self.out_names: tuple = ()

    @abstractmethod
    def open(self, stop_time: float) -> None:
        """Instantiate, set the start parameters, initialise (the experiment runs from 0 to ``stop_time``)."""

    def bind(self, buf: list, in_names, in_src, out_names, out0: int, n_pre: int) -> None:
        """Wire the component to the master's buffer ``buf``: input ``in_names[j]`` is read from
        ``buf[in_src[j]]``, the outputs ``out_names`` are written from ``buf[out0]`` on, the first
        ``n_pre`` of them (no feedthrough) by :meth:`read_pre`; then :meth:`prepare` the step calls."""
        self.buf = buf
        self.in_names, self.in_src = tuple(in_names), tuple(in_src)
        #: buf -> the tuple of the input values in in_names order (one C call), or None without inputs
        self.take = _taker(self.in_src)
        self.out_names, self.out0, self.n_pre = tuple(out_names), out0, n_pre
        self.n_out = len(self.out_names)
        self.prepare()

    @abstractmethod
    def prepare(self) -> None:
        """Set up what the step calls use (value references, value arrays), after :meth:`bind`."""

    @abstractmethod
    def read_all(self) -> None:
        """Get every output it delivers into the buffer (the state at the start, before any step)."""

    @abstractmethod
    def read_pre(self, t: float) -> None:
        """Get the first ``n_pre`` outputs (no direct feedthrough) into the buffer, before inputs are set."""

    def gather(self) -> None:
        """Copy its inputs from the buffer into its input values (:attr:`inputs_view`); no call."""
        if self.take is not None:
            self.ival[:] = self.take(self.buf)

    @abstractmethod
    def exchange(self, t: float) -> None:
        """Set all inputs (already gathered) and get the outputs it still owes at ``t``, one call each."""

    @abstractmethod
    def set_inputs(self, t: float) -> None:
        """Set all inputs (already gathered), in one call; get nothing (``osp-fixed-step``)."""

    @abstractmethod
    def gs_step(self, t: float, h: float) -> None:
        """The Gauss-Seidel hot path: :meth:`gather`, :meth:`exchange` and :meth:`do_step` in one."""

    @abstractmethod
    def do_step(self, t: float, h: float) -> None:
        """Advance from ``t`` to ``t + h``."""

    @abstractmethod
    def set_parameter(self, name: str, value, t: float) -> None:
        """Set the parameter ``name`` to ``value`` at ``t`` (a scenario event)."""

    @abstractmethod
    def close(self) -> None:
        """End and free the instance (always called, after an error too; never raises for a failed one)."""
