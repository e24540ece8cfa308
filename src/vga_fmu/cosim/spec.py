"""The validated scenario as plain data (:class:`Scenario` and its parts), and the schema's names.

Built by :func:`vga_fmu.cosim.scenario.load_scenario`; the algorithm and the
backends run from it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from . import interface as itf
from .metrics import METRICS  # the kinds of metric: one table, vga_fmu.cosim.metrics.KINDS

#: folder of the built-in wirings (``wiring: actuator``)
WIRING_DIR = Path(__file__).resolve().parent / "wiring"
ALGORITHMS = ("gauss-seidel", "jacobi", "osp-fixed-step")
BACKENDS = ("fmu", "direct")
#: what a metric takes besides its kind
METRIC_OPTIONS = ("from", "to", "divide_by", "unit")
SECTIONS = ("name", "description", "wiring", "components", "connections", "inputs", "simulation",
            "record", "events", "summary", "expect", "plots")
WIRING_SECTIONS = ("description", "components", "connections", "inputs")
NAME_PATTERN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: a scenario (or sweep) name names a results folder: one plain folder name, not hidden, not '.' or '..'
SCENARIO_NAME_PATTERN = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9_.-]*$")
GRID_TOL = 1e-9


def plain_name(name) -> bool:
    """True if ``name`` is a plain folder name: letters, digits, ``_ - .``, not starting with a dot."""
    return isinstance(name, str) and len(name) <= 128 and bool(SCENARIO_NAME_PATTERN.match(name))


@dataclass
class Component:
    name: str
    model: str  # contract name or FMU path
    interface: itf.Interface
    parameters: dict = field(default_factory=dict)
    step_multiple: int = 1
    unconnected: tuple = ()
    fmi: int = 2  # FMI version of a contract component's FMU: 2 (fmus/) or 3 (fmus/fmi3/)

    @property
    def contract(self) -> bool:
        return self.interface.contract


@dataclass(frozen=True)
class Connection:
    src: str  # component
    src_var: str
    dst: str
    dst_var: str

    def __str__(self):
        return f"{self.src}.{self.src_var} -> {self.dst}.{self.dst_var}"


@dataclass
class Event:
    time: float
    step: int  # base-step index at which it applies
    parameters: dict = field(default_factory=dict)  # (component, name) -> value
    inputs: dict = field(default_factory=dict)  # (component, input) -> Signal


@dataclass
class Metric:
    name: str
    kind: str
    a: str
    b: str | None = None  # metric of a - b
    t_from: float = 0.0
    t_to: float | None = None
    divide_by: str | None = None  # as written: a number or an expression of parameters
    divisor: float = 1.0  # its value (start values of the parameters)
    unit: str | None = None  # stated unit of the result (default: from the variable)
    terms: tuple = ()  # {KIND: {sum: [a, ...]}}: the metric of the sum of these (a is the first)


@dataclass
class Plot:
    file: str
    title: str
    panels: list  # [{"y": [...], "ylabel": str, "title": str, "labels": [...], "show": ..., ...}]
    columns: int | None = None  # panels per row (None: all in one row)


@dataclass
class Scenario:
    name: str
    description: str
    source: str  # file name (or "<dict>")
    components: dict  # name -> Component, in document order
    connections: list  # Connection
    inputs: dict  # (component, input) -> Signal
    stop_time: float
    step: float
    algorithm: str
    record_interval: int  # in base steps
    record: list  # "component.variable"
    events: list  # Event, sorted by time
    metrics: list  # Metric
    plots: list  # Plot
    base_dir: Path | None = None
    overrides: dict = field(default_factory=dict)  # as given to load_scenario
    expectations: list = field(default_factory=list)  # expect.Expectation, in document order

    @property
    def n_steps(self) -> int:
        return int(round(self.stop_time / self.step))
