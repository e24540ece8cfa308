"""Master algorithms: Gauss-Seidel and Jacobi stepping, multi-rate, and the delays they imply.

Semantics of a component (FMI 2.0 co-simulation, docs/scenarios.md "Stepping"):
after its inputs are set at a communication point t, its outputs are the
values at t, computed from its state and those inputs (direct feedthrough as
declared in ``ModelStructure/Outputs``); ``doStep(t, h)`` then advances its
state with the inputs held.

Time grid: base step h, points t_k = k h, k = 0 .. n with n h = stop_time.
Component c has an integer multiple m_c: it exchanges and steps only at
k % m_c == 0 with step m_c h; in between its outputs are held (zero-order
hold) and it does not see its inputs change. At k = n every component is
evaluated (inputs set, outputs got) without a step, so the results include
t = stop_time.

**Gauss-Seidel** (default). The components are ordered so that every
connection whose source output has direct feedthrough goes from an earlier to
a later component (a topological order; ties keep the document order; a cycle
of such connections is an algebraic loop and is refused). Per point t_k:

1. outputs without feedthrough that an earlier (or the same) component
   consumes are got first (``read_pre``): they depend on the state only;
2. each active component in order: set all its inputs from the latest
   values, get its outputs, doStep.

Every connection then carries the value at the same instant t_k: no delay
(except the hold of a slower source). For the actuator wiring the order is
kinematics -> force -> angle -> current -> drive, the drive's gamma and I are
read in step 1, and the numbers equal :meth:`vga_fmu.actuator.Actuator.control_step`.

**Jacobi.** Per point t_k every active component first gathers its inputs
from the values of the previous point t_{k-1} (external signals are sampled at
t_k), then all set, get and step. Every connection is delayed by one base step
h (plus the hold of a slower source); the components are independent within
a step (they could run in parallel).

**OSP fixed step** (``algorithm: osp-fixed-step``): the exchange of Open
Simulation Platform's libcosim fixed-step algorithm, which runs the SSP export
(:mod:`vga_fmu.ssp`). Per point t_k every active component's outputs are read
first, from its state at t_k and the inputs it held over the step that ended
there; they are recorded; then every component takes its inputs from them and
steps. A connection from an output without direct feedthrough carries the
value at t_k (no delay); through direct feedthrough the source's inputs are one
base step old, so such a path is delayed by one base step. The components are
independent within a step; no order is needed (algebraic loops are allowed).
A recorded input is the value used over the step that ended at t_k.
"""

from __future__ import annotations

import math

from .spec import Connection


def order_components(comps: dict, conns: list) -> list[str]:
    """Gauss-Seidel order of the component names (see the module docstring).

    Raises
    ------
    ValueError
        naming the components of an algebraic loop.
    """
    names = list(comps)
    after = {n: set() for n in names}  # n -> components that must come after n
    for c in conns:
        if comps[c.src].interface.feedthrough(c.src_var):
            if c.src == c.dst:
                raise ValueError(f"algebraic loop: {c} connects an output with direct feedthrough to its "
                                 "own component; use simulation.algorithm: jacobi")
            after[c.src].add(c.dst)
    indeg = {n: 0 for n in names}
    for n in names:
        for m in after[n]:
            indeg[m] += 1
    order, ready = [], [n for n in names if indeg[n] == 0]
    while ready:
        n = ready.pop(0)
        order.append(n)
        for m in [x for x in names if x in after[n]]:
            indeg[m] -= 1
            if indeg[m] == 0:
                ready.append(m)
                ready.sort(key=names.index)
    if len(order) < len(names):
        loop = [n for n in names if n not in order]
        raise ValueError("algebraic loop through " + ", ".join(loop) + ": every component in it has an "
                         "output with direct feedthrough feeding the next; use simulation.algorithm: jacobi "
                         "(one-step delay on every connection)")
    return order


def connection_delays(scenario) -> dict:
    """Connection -> a short description of the delay the chosen algorithm implies."""
    comps = scenario.components
    out = {}
    for c in scenario.connections:
        ms, md = comps[c.src].step_multiple, comps[c.dst].step_multiple
        base = "one base step" if scenario.algorithm == "jacobi" else "none"
        if scenario.algorithm == "osp-fixed-step":
            base = "one base step (direct feedthrough)" if comps[c.src].interface.feedthrough(c.src_var) \
                else "none"
        hold = "" if md % ms == 0 else f", source held up to {ms - 1} base step(s)"
        out[str(c)] = base + hold
    return out


class Master:
    """Runs a validated scenario on backend components (one per scenario component).

    Parameters
    ----------
    scenario : Scenario
    components : dict
        name -> backend component (already ``open``-ed), see :mod:`.backends`.
    inputs : dict
        (component, input) -> list of values on the grid t_k, k = 0..n
        (from :func:`.manipulators.sample_inputs`).
    recorder : Recorder
    events : ParameterEvents
    """

    def __init__(self, scenario, components: dict, inputs: dict, recorder, events):
        self.s = scenario
        self.comps = components
        self.recorder, self.events = recorder, events
        jacobi = scenario.algorithm != "gauss-seidel"  # jacobi, osp-fixed-step: document order, no pre reads
        self.order = list(scenario.components) if jacobi else order_components(
            scenario.components, scenario.connections)
        pos = {n: i for i, n in enumerate(self.order)}
        needed = {n: [] for n in self.order}  # outputs each component must deliver
        for c in scenario.connections:
            if c.src_var not in needed[c.src]:
                needed[c.src].append(c.src_var)
        for ref in scenario.record:
            cn, vn = ref.split(".", 1)
            if scenario.components[cn].interface.variables[vn].causality == "output" \
                    and vn not in needed[cn]:
                needed[cn].append(vn)
        # split: outputs without feedthrough read before the inputs are set
        pre = {n: [] for n in self.order}
        for c in scenario.connections:
            iface = scenario.components[c.src].interface
            if not jacobi and not iface.feedthrough(c.src_var) and pos[c.dst] <= pos[c.src]:
                if c.src_var not in pre[c.src]:
                    pre[c.src].append(c.src_var)
        if not jacobi:  # everything without feedthrough goes with the pre read of a split component
            for n in self.order:
                if pre[n]:
                    iface = scenario.components[n].interface
                    pre[n] = [v for v in needed[n] if not iface.feedthrough(v)]
        self.buf: list[float] = []
        self.slot: dict = {}
        for n in self.order:
            outs = pre[n] + [v for v in needed[n] if v not in pre[n]]
            for v in outs:
                self.slot[(n, v)] = len(self.buf)
                self.buf.append(0.0)
            self.comps[n]._outs = outs
        for key in scenario.inputs:
            self.slot[key] = len(self.buf)
            self.buf.append(0.0)
        src_of = {(c.dst, c.dst_var): (c.src, c.src_var) for c in scenario.connections}
        for n in self.order:
            comp = scenario.components[n]
            in_names, in_src = [], []
            for v in comp.interface.of("input"):
                key = (n, v.name)
                if key in src_of:
                    in_names.append(v.name)
                    in_src.append(self.slot[src_of[key]])
                elif key in scenario.inputs:
                    in_names.append(v.name)
                    in_src.append(self.slot[key])
            outs = self.comps[n]._outs
            self.comps[n].bind(self.buf, in_names, in_src, outs, self.slot[(n, outs[0])] if outs else 0,
                               len(pre[n]))
        self.split = {n: bool(pre[n]) for n in self.order}
        self.ext = [(self.slot[key], values) for key, values in inputs.items()]
        # schedule over one period of the step multiples
        mult = {n: scenario.components[n].step_multiple for n in self.order}
        period = 1
        for m in mult.values():
            period = period * m // math.gcd(period, m)
        h = scenario.step
        self.pattern = []
        for r in range(period):
            act = [(self.comps[n], mult[n] * h) for n in self.order if r % mult[n] == 0]
            pre_act = [self.comps[n] for n in self.order if r % mult[n] == 0 and self.split[n]]
            self.pattern.append((act, pre_act))
        self.period = period
        recorder.bind(self._getters())

    def _getters(self):
        """(container, index) per recorded variable: the master buffer or a component's input array."""
        out = []
        for ref in self.s.record:
            cn, vn = ref.split(".", 1)
            v = self.s.components[cn].interface.variables[vn]
            if v.causality == "output":
                out.append((self.buf, self.slot[(cn, vn)]))
            else:
                comp = self.comps[cn]
                if vn in comp.in_names:
                    out.append((comp.inputs_view, comp.in_names.index(vn)))
                else:  # deliberately unconnected: its start value
                    out.append(([float(v.start or 0.0)], 0))
        return out

    def initialise(self) -> None:
        """Outputs at t = 0 from the start values (what Jacobi's first step reads)."""
        for n in self.order:
            c = self.comps[n]
            if c.n_out:
                c.read_all()

    def run(self, progress=None) -> None:
        """Step the run; a stop request (:data:`STOP`) made meanwhile is raised between two steps."""
        deferring, STOP.deferring = STOP.deferring, True
        try:
            self._run(progress)
        finally:
            STOP.deferring = deferring
        if not deferring:
            STOP.raise_pending()

    def _run(self, progress=None) -> None:
        s = self.s
        stop = STOP
        n, h = s.n_steps, s.step
        jacobi = s.algorithm == "jacobi"
        osp = s.algorithm == "osp-fixed-step"
        pattern, period, ext, buf = self.pattern, self.period, self.ext, self.buf
        rec, rec_k = self.recorder, s.record_interval
        events = self.events
        next_event = events.next_step()
        tick = max(1, n // 100)
        next_tick = tick if progress is not None else n + 1
        self.initialise()
        for k in range(n + 1):
            if stop.pending is not None:
                stop.raise_pending()
            t = k * h
            if k == next_event:
                events.apply(k, t, self.comps)
                next_event = events.next_step()
            for slot, values in ext:
                buf[slot] = values[k]
            act, pre_act = pattern[k % period]
            final = k == n
            if osp:
                for c, _hc in act:
                    if c.n_out:
                        c.read_all()  # from the state at t and the inputs held over the last step
                if k == 0:
                    for c, _hc in act:
                        c.gather()  # so that t = 0 records the first inputs
                if k % rec_k == 0:
                    rec.record(k // rec_k, t)
                if not final:
                    for c, _hc in act:
                        c.gather()
                    for c, hc in act:
                        c.set_inputs(t)
                        c.do_step(t, hc)
            elif jacobi:
                for c, _hc in act:
                    c.gather()
                for c, hc in act:
                    c.exchange(t)
                    if not final:
                        c.do_step(t, hc)
            else:
                for c in pre_act:
                    c.read_pre(t)
                if final:
                    for c, _hc in act:
                        c.gather()
                        c.exchange(t)
                else:
                    for c, hc in act:
                        c.gs_step(t, hc)
            if k % rec_k == 0 and not osp:
                rec.record(k // rec_k, t)
            if k == next_tick and k < n:
                progress(k, n)
                next_tick += tick
        if progress is not None:
            progress(n, n)


class _Stop:
    """A stop request (SIGTERM, Ctrl-C) deferred while the master steps the components.

    pythonfmu FMUs run Python in this interpreter: an exception raised by a
    signal handler inside an FMU's doStep would be caught there and turned
    into a fatal status. So while :func:`vga_fmu.cosim.run.run_scenario` opens,
    steps and closes the components, the handlers of ``vga-fmu run``
    (:func:`vga_fmu.cosim.clitools.on_signals`) only record the request here, and
    it is raised between two calls (two steps of :meth:`Master.run`).
    """

    deferring = False
    pending = None  # the exception class to raise

    def request(self, exc) -> None:
        """Raise ``exc`` now, or between two steps if the master is stepping (a second request while
        one is pending raises at once: a component that never returns cannot hold the process)."""
        if self.deferring and self.pending is None:
            self.pending = exc
        else:
            self.pending = None
            raise exc()

    def raise_pending(self) -> None:
        exc, self.pending = self.pending, None
        if exc is not None:
            raise exc()


#: the one stop request of this process
STOP = _Stop()

__all__ = ["Connection", "Master", "order_components", "connection_delays", "STOP"]
