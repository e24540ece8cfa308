"""What the master's commands share (``vga-fmu run``, ``validate``, ``test``, ``sweep``, ``ssp``):
``--set`` pairs, SIGTERM handled like Ctrl-C, the progress line, the log, the lines of ``-v`` and the
metrics (their options: :func:`vga_fmu.cli.cosim.add_run_options`)."""

from __future__ import annotations

import sys
import time
from pathlib import Path


def parse_sets(items, scenario: str = "overrides") -> dict:
    """``--set key=value`` pairs; values are read as (safe) YAML (``false``, ``0.3``, ``{constant: 3}``).

    A value that cannot be read raises :class:`ScenarioError` naming the scenario file and the key.
    """
    from .overrides import parse_sets as pairs
    from .problems import ScenarioError

    out, bad = pairs(items)
    if bad:
        raise ScenarioError([f"{scenario}: --set {key}: {msg}" for key, msg in bad])
    return out


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (every FMU freed)."""


def on_signals(sigint: bool = True):
    """Handle SIGTERM like Ctrl-C: raise :class:`Terminated` (``KeyboardInterrupt`` for SIGINT), deferred
    to the next step while the master steps FMUs (:data:`vga_fmu.cosim.algorithm.STOP`).

    Returns a function restoring the previous handlers.
    """
    import signal

    from .algorithm import STOP

    def on_term(signum, frame):
        STOP.request(Terminated)

    def on_int(signum, frame):
        STOP.request(KeyboardInterrupt)

    wanted = [(signal.SIGTERM, on_term)] + ([(signal.SIGINT, on_int)] if sigint else [])
    old = []
    try:
        for sig, handler in wanted:
            old.append((sig, signal.signal(sig, handler)))
    except ValueError:  # not the main thread: no handlers
        pass

    def restore():
        for sig, handler in old:
            signal.signal(sig, handler)
        STOP.pending = None

    return restore


def on_sigterm():
    """SIGTERM handled like SIGINT (:func:`on_signals` for SIGTERM only); returns the restoring function."""
    return on_signals(sigint=False)


class Progress:
    """Progress on stderr for runs longer than a second (throttled).

    Its clock starts at :meth:`start` (``run_scenario`` calls it when the master starts, after the
    FMU build and loading, which are reported as their own stages); the ETA comes from the rate
    measured since the first progress point (:class:`vga_fmu.progress.Eta`), none until meaningful.
    """

    def __init__(self, name: str, stop_time: float, stream=sys.stderr):
        self.name, self.stop_time, self.stream = name, stop_time, stream
        self.start()
        self.tty = getattr(stream, "isatty", lambda: False)()

    def start(self) -> None:
        from ..progress import Eta

        self.t0 = time.perf_counter()
        self.last = 0.0
        self.shown = False
        self.eta = None
        self._eta_cls = Eta

    def __call__(self, k: int, n: int) -> None:
        from ..progress import format_eta

        if self.eta is None:
            self.eta = self._eta_cls(n)
        left = self.eta.update(k)
        now = time.perf_counter() - self.t0
        done = k >= n
        if now < 1.0 or (not done and now - self.last < (0.25 if self.tty else 5.0)):
            return
        self.last = now
        frac = k / n if n else 1.0
        tail = "done" if done else format_eta(left)
        msg = (f"run {self.name}: {100 * frac:5.1f} %  t = {frac * self.stop_time:.4g} s  "
               f"(elapsed {now:.1f} s, {tail})")
        if self.tty:
            self.stream.write("\r" + msg + ("\n" if done else ""))
        else:
            self.stream.write(msg + "\n")
        self.stream.flush()
        self.shown = True


def log_once(code: bool = True):
    """A ``log`` for run_scenario that prints each message to stderr, the per-step code line only the
    first time it differs from the last one shown, or never (``code`` false: ``run`` prints it in its
    summary), so that a command says it once."""
    shown = [None]

    def log(msg: str) -> None:
        if msg.startswith("per-step code:"):
            if msg == shown[0] or not code:
                return
            shown[0] = msg
        print(msg, file=sys.stderr)
    return log


def rtf_text(rtf: float) -> str:
    """The real-time factor with its direction, e.g. 'real-time factor 2.4 (simulated s per wall s)':
    above 1 faster than real time."""
    if rtf is None:
        return "real-time factor not measured (no run time)"
    return f"real-time factor {rtf:.2g} (simulated s per wall s)" if rtf < 10 else \
        f"real-time factor {rtf:.0f} (simulated s per wall s)"


def interruptible(command: str, job, note: str = "") -> int:
    """``job()`` with SIGTERM handled like Ctrl-C (:func:`on_signals`): its exit status, or 143
    (terminated) / 130 (interrupted) with a message ``vga-fmu COMMAND: ...; every FMU freed`` + note."""
    restore = on_signals()
    try:
        return job()
    except Terminated:
        print(f"\nvga-fmu {command}: terminated (SIGTERM); every FMU freed{note}", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print(f"\nvga-fmu {command}: interrupted; every FMU freed{note}", file=sys.stderr)
        return 130
    finally:
        restore()


def _shown_path(path) -> str:
    """A file path relative to the working directory where it lies below it, else as it is."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return str(path)


def verbose_lines(summary: dict) -> list:
    """The lines ``run -v`` / ``test -v`` add about a run: each component in stepping order (its FMU or
    class, GUID, rate, parameters set), each connection's delay, the wall times."""
    comps, fmus = summary.get("components", {}), summary.get("provenance", {}).get("fmus", {})
    multiples = summary.get("step_multiples", {})
    step = summary.get("step") or 0.0
    lines = [f"  components, in stepping order ({summary.get('algorithm')}):"]
    for name in summary.get("order", list(comps)):
        c, f = comps.get(name, {}), fmus.get(name, {})
        what = _shown_path(f.get("file") or c.get("fmu") or c.get("class") or "?")
        k = multiples.get(name, 1)
        rate = f"every {k * step:g} s" + (f" (x{k})" if k > 1 else "")
        lines.append(f"    {name:12s} {what}" + (f", guid {f['guid']}" if f.get("guid") else "") + f", {rate}")
        if c.get("parameters"):
            lines.append("      parameters: " + ", ".join(f"{k}={v}" for k, v in c["parameters"].items()))
    delays = summary.get("connection_delays", {})
    if delays:
        lines.append("  connections and their delays:")
        lines += [f"    {conn}: {d}" for conn, d in delays.items()]
    for ev in summary.get("events_applied", []):
        lines.append(f"  event applied: {ev}")
    lines.append(f"  wall time: build and load {summary.get('wall_time_build_s', 0.0):.2f} s, "
                 f"run {summary.get('wall_time_run_s', 0.0):.2f} s, total {summary.get('wall_time_total_s', 0.0):.2f} s"
                 f" (Python {summary.get('python', '?')})")
    return lines


def _definition_text(d: dict) -> str:
    """What a metric measures, from its definition in summary.json: kind, of what, the window."""
    window = ""
    if d.get("from") is not None or d.get("to") is not None:
        window = f" over t = {d.get('from', 0):g} .. " + ("end" if d.get("to") is None else f"{d['to']:g}") + " s"
    of = d.get("of", "?")
    if isinstance(of, dict):
        of = ", ".join(f"{k}: {v}" for k, v in of.items())
    elif isinstance(of, (list, tuple)):
        of = ", ".join(map(str, of))
    per = f", divided by {d['divide_by']}" if d.get("divide_by") not in (None, 1, 1.0) else ""
    return f"{d.get('kind', '?')} of {of}{window}{per}"


def print_metrics(metrics: dict, definitions: dict, verbose: bool = False, indent: str = "  ",
                  stream=None) -> None:
    """One line per metric (value and unit; ``verbose``: and what it measures); an energy split one line.
    Written to ``stream`` (default: the current stdout)."""
    from ..report import unit_text

    out = sys.stdout if stream is None else stream
    for name, value in metrics.items():
        d = definitions.get(name, {})
        unit = unit_text(d.get("unit", ""))
        if isinstance(value, dict):  # an energy split: one line per term
            print(f"{indent}{name}: " + ", ".join(f"{k} {v:.6g}" for k, v in value.items()) + f" [{unit}]",
                  file=out)
        else:
            print(f"{indent}{name:32s} {value:12.6g} {unit}", file=out)
        if verbose and d:
            print(f"{indent}    {_definition_text(d)}", file=out)
