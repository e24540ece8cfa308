"""The sweep engine: run the points not cached, cache each as it finishes, write the table and plot.

The parent process owns the results: it writes one small JSON file per finished
point into ``DIR/cache/`` (:mod:`.cache`), so an interrupted sweep resumes where
it stopped and Dask workers need no write access to ``DIR``. When every point is
done the table ``DIR/sweep.csv`` (one row per point, in the sweep's point order,
whatever order the points finished in) and the plot ``DIR/sweep.png``
(:mod:`.plot`) are written, each whole or not at all.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..files import read_csv, write_json_atomic, write_rows_csv
from .cache import MARKER, FolderLock, check_out_dir, encode_metrics, point_key, read_entry, scenario_digest
from .executors import DaskRunner, LocalRunner, default_workers
from .plot import plot
from .spec import Sweep, resolve_point


class Progress:
    """A plain-text progress bar on stderr (one line per update when not a terminal).

    The ETA is the points left over the rate measured in this run, from its first finished point to
    its latest: it is shown once ``warm`` points have finished in this run (default: one more than
    the workers, so that the rate spans more than the first wave of points that started together),
    and not before. Points taken from the cache count as done, never in the rate.
    """

    def __init__(self, total: int, done: int = 0, label: str = "sweep", stream=None, width: int = 30,
                 warm: int = 3):
        self.total, self.done, self.label, self.width = total, done, label, width
        self.warm = max(2, warm)
        self.stream = stream if stream is not None else sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.monotonic()
        self.t_first = self.t_latest = None  # the first and latest point finished in this run
        self.start_done = done
        self.failed = 0
        self._last = 0.0
        self.show()

    def update(self, n: int = 1, failed: bool = False):
        now = time.monotonic()
        if self.t_first is None:
            self.t_first = now
            self.first_n = n
        self.t_latest = now
        self.done += n
        self.failed += int(failed)
        self.show()

    def eta(self) -> float | None:
        """Seconds left at the rate measured in this run, or None while that rate is not yet meaningful."""
        ran = self.done - self.start_done
        if ran < self.warm or self.t_first is None or self.t_latest <= self.t_first:
            return None
        rate = (ran - self.first_n) / (self.t_latest - self.t_first)
        return (self.total - self.done) / rate if rate > 0 else None

    def show(self):
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(round(frac * self.width))
        el = time.monotonic() - self.t0
        eta = self.eta()
        eta_s = f", eta {eta:5.0f} s" if eta is not None and self.done < self.total else ""
        fail = f", {self.failed} failed" if self.failed else ""
        msg = (f"{self.label}: [{bar:<{self.width}}] {self.done}/{self.total} points"
               f"{fail}, {el:5.0f} s elapsed{eta_s}")
        if self.tty:
            self.stream.write("\r" + msg + ("\n" if self.done >= self.total else "\x1b[K"))
        else:  # a log: one line a second at most, and the last one
            now = time.monotonic()
            if self.done < self.total and now - self._last < 1.0 and self._last > 0:
                return
            self._last = now
            self.stream.write(msg + "\n")
        self.stream.flush()


@dataclass
class SweepResult:
    table: Path | None
    plot: Path | None
    columns: list[str]
    rows: list[list]
    computed: int  # points run in this call
    cached: int  # points taken from the cache
    errors: dict  # point index -> error text


def run(sweep: Sweep, out_dir, workers: int | None = None, dask=None, progress: bool = True,
        on_point=None, write_plot: bool = True) -> SweepResult:
    """Run every point of ``sweep`` that is not cached; write ``sweep.csv`` and ``sweep.png`` in ``out_dir``.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default: the number of CPUs). Ignored with ``dask``.
    dask : str or distributed.Client, optional
        Scheduler address (``tcp://host:8786``) or a client: run the points on
        that Dask cluster instead of local processes.
    on_point : callable, optional
        Called in this process as ``on_point(index, status, result)`` after each
        point finishes (and is cached).

    A KeyboardInterrupt cancels the points not yet finished and propagates;
    the finished ones stay cached and the table is not written.
    """
    out_dir = Path(out_dir)
    check_out_dir(out_dir, sweep.name)
    lock = FolderLock(out_dir, sweep.name)  # a second sweep into this folder now is refused
    try:
        return _run_locked(sweep, out_dir, workers, dask, progress, on_point, write_plot)
    finally:
        lock.release()


def _run_locked(sweep, out_dir: Path, workers, dask, progress, on_point, write_plot) -> SweepResult:
    check_out_dir(out_dir, sweep.name)  # again, under the lock: another sweep may have marked it since
    cache_dir = out_dir / "cache"
    if not (out_dir / MARKER).is_file():
        write_json_atomic(out_dir / MARKER, {"written_by": "vga-fmu sweep", "sweep": sweep.name,
                                             "files": ["sweep.csv", "sweep.png", "report.html", "cache/"]})
    digest = scenario_digest(sweep.scenario)
    keys = [point_key(sweep, p, digest) for p in sweep.points]
    results: dict[int, dict] = {}
    unusable = []
    for i, k in enumerate(keys):
        m, problem = read_entry(cache_dir / f"{k}.json", k, sweep.points[i], _declared(sweep))
        if m is not None:
            results[i] = m
        elif problem is not None:
            unusable.append(f"cache/{k}.json {problem}")
    if unusable:  # one note for all of them
        print(f"{sweep.source or sweep.name}: {len(unusable)} cache entr{'y' if len(unusable) == 1 else 'ies'} "
              f"not usable, recomputed: {'; '.join(unusable[:3])}{'; ...' if len(unusable) > 3 else ''}",
              file=sys.stderr)
    n_cached = len(results)
    # one run per distinct key (duplicate points share it)
    todo: dict[str, list[int]] = {}
    for i, k in enumerate(keys):
        if i not in results:
            todo.setdefault(k, []).append(i)
    errors: dict[int, str] = {}
    n_workers = workers or default_workers()
    bar = Progress(len(keys), n_cached, label=sweep.name, warm=1 + (n_workers if dask is None else 2)) \
        if progress else None
    if todo:
        runner = DaskRunner(dask) if dask is not None else LocalRunner(n_workers)
        cancel = True
        try:
            if hasattr(runner, "ship"):
                runner.ship(sweep)  # a cluster need not see this machine's files
            fut_key = {}
            # longest points first when the point function can tell (fewer idle workers at the end)
            cost = getattr(resolve_point(sweep.point), "cost", None)
            if cost is not None:
                todo = dict(sorted(todo.items(), key=lambda kv: -cost(sweep.points[kv[1][0]])))
            for k, idx in todo.items():
                fut_key[runner.submit(sweep.point, sweep.points[idx[0]], sweep.scenario, k)] = k
            for fut in runner.completed(fut_key):
                k = fut_key[fut]
                status, res = fut.result()
                idx = todo[k]
                missing = [m for m in _declared(sweep) or [] if status == "ok" and m not in res]
                if missing:
                    status, res = "error", (f"the point function returned no metric {missing[0]!r} (the sweep's "
                                            f"metrics; it returned {', '.join(res) or 'none'})")
                if status == "ok":
                    write_json_atomic(cache_dir / f"{k}.json",
                                      {"key": k, "values": sweep.points[idx[0]], "metrics": encode_metrics(res),
                                       "point": sweep.point}, sort_keys=False)  # keep metric order
                    for i in idx:
                        results[i] = res
                else:
                    for i in idx:
                        errors[i] = res
                if bar:
                    bar.update(len(idx), failed=status != "ok")
                if on_point is not None:
                    on_point(idx[0], status, res)
            cancel = False
        finally:
            runner.close(cancel)
    columns, rows = table(sweep, results, errors)
    csv_path = write_rows_csv(out_dir / "sweep.csv", columns, rows)
    png = None
    if write_plot:
        try:
            png = plot(sweep, columns, rows, out_dir / "sweep.png")
        except (ValueError, OverflowError, FloatingPointError) as e:  # e.g. values too large to scale an axis
            print(f"{sweep.source or sweep.name}: plot: sweep.png not written ({type(e).__name__}: {e}); "
                  f"the table {csv_path} is written", file=sys.stderr)
    from ..report import write_sweep_report  # report.html: the table, the plot and what ran

    write_sweep_report(out_dir, sweep)
    return SweepResult(csv_path, png, columns, rows, computed=len(keys) - n_cached - len(errors),
                       cached=n_cached, errors=errors)


def _declared(sweep: Sweep) -> list[str] | None:
    """The metrics a sweep declares (those that are not also keys of its points), or None."""
    if sweep.metrics is None:
        return None
    keys = set(sweep.keys)
    return [m for m in sweep.metrics if m not in keys]


def table(sweep: Sweep, results: dict, errors: dict) -> tuple[list[str], list[list]]:
    """Columns and rows of the results table, in the sweep's point order."""
    if sweep.metrics is not None:
        metric_names = list(sweep.metrics)
    else:
        seen: dict[str, None] = {}
        for i in range(len(sweep.points)):
            for m in results.get(i, {}):
                seen.setdefault(m, None)
        metric_names = list(seen)
    keys = sweep.keys
    metric_names = [m for m in metric_names if m not in keys]
    columns = keys + metric_names + (["error"] if errors else [])
    rows = []
    for i, p in enumerate(sweep.points):
        r = results.get(i, {})
        row = [p.get(k) for k in keys] + [r.get(m) for m in metric_names]
        if errors:
            row.append(errors.get(i, ""))
        rows.append(row)
    return columns, rows


def read_table(path) -> list[dict]:
    """The rows of a sweep table (strings; see :func:`vga_fmu.files.read_csv`)."""
    return read_csv(path)
