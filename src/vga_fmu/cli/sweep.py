"""``vga-fmu sweep``: the command line of the sweep engine (:mod:`vga_fmu.sweep`), and
``python -m vga_fmu.sweep.report`` (:mod:`vga_fmu.sweep.report`)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..sweep import report as map_report
from ..sweep.cache import OutputError, check_out_dir
from ..sweep.engine import run
from ..sweep.spec import SweepError, load


def cmd_sweep(args) -> int:
    """``vga-fmu sweep SWEEP.yaml [--out DIR] [--workers N] [--dask ADDRESS] [--allow-import]``."""
    from ..cosim.clitools import Terminated, on_signals

    # SIGTERM unwinds like Ctrl-C: the workers are ended, finished points kept; SIGINT handled here
    # too (as `vga-fmu run` does), also when the shell started the sweep with SIGINT ignored (a job
    # in the background, where only an explicit kill -INT reaches it)
    restore = on_signals()
    try:
        return _sweep(args)
    except KeyboardInterrupt as e:
        out = getattr(args, "_out", None)
        n = len(list((out / "cache").glob("*.json"))) if out is not None else 0
        what = "terminated (SIGTERM)" if isinstance(e, Terminated) else "interrupted"
        print(f"\n{what}: {n} finished point(s) cached in {out / 'cache' if out else '(none)'}; "
              f"run the same command again to resume", file=sys.stderr)
        return 143 if isinstance(e, Terminated) else 130
    finally:
        restore()


def _sweep(args) -> int:
    try:
        sweep = load(args.sweep, allow_import=getattr(args, "allow_import", False))
    except SweepError as e:
        for p in e.problems:
            print(p, file=sys.stderr)
        return 2
    if args.dask is not None:
        from ..sweep.executors import DaskAddressError, check_dask_address

        try:
            check_dask_address(args.dask)
        except DaskAddressError as e:
            print(f"vga-fmu sweep: {e}", file=sys.stderr)
            return 2
    out = Path(args.out) if args.out else Path("results") / "sweeps" / sweep.name
    args._out = out
    try:
        check_out_dir(out, sweep.name)
    except OutputError as e:
        print(f"{args.sweep}: --out: {e}", file=sys.stderr)
        return 2
    if args.workers is not None and args.workers < 1:
        print(f"{args.sweep}: --workers: must be at least 1, got {args.workers}", file=sys.stderr)
        return 2
    try:
        res = run(sweep, out, workers=args.workers, dask=args.dask, progress=not getattr(args, "quiet", False))
    except OutputError as e:  # refused before anything ran: another sweep's folder, or one being written now
        print(f"{args.sweep}: --out: {e}", file=sys.stderr)
        return 2
    except (OSError, RuntimeError) as e:  # an output that became unwritable, no Dask worker
        print(f"vga-fmu sweep: {args.sweep}: {e}", file=sys.stderr)
        return 1
    print(f"{res.table} ({len(res.rows)} points: {res.computed} run, {res.cached} from cache)")
    if res.plot:
        print(res.plot)
    for i, msg in sorted(res.errors.items()):
        print(f"point {i} {sweep.points[i]} failed: {msg}", file=sys.stderr)
    return 1 if res.errors else 0


def add_parser(sub) -> None:
    """Register the ``sweep`` subcommand on an argparse subparsers object."""
    s = sub.add_parser("sweep", help="run a scenario over a grid or list of values, in parallel")
    s.add_argument("sweep", help="sweep YAML file (docs/sweeps.md)")
    s.add_argument("-o", "--out", default=None, help="output folder (default: results/sweeps/<name>)")
    s.add_argument("-w", "--workers", type=int, default=None,
                   help="local worker processes (default: number of CPUs)")
    s.add_argument("--dask", default=None, metavar="SCHEDULER_ADDRESS",
                   help="run the points on this Dask distributed scheduler (e.g. tcp://host:8786; "
                        "refused unless scheme://host:port; a scheduler that does not answer within 30 s ends "
                        "the sweep with a message)")
    s.add_argument("--allow-import", action="store_true",
                   help="let the sweep file name a point function outside vga-fmu's own (imports and runs "
                        "that module's code: only for sweep files you trust)")
    s.add_argument("-q", "--quiet", action="store_true",
                   help="no progress bar: only the table's and the plot's lines and the points that failed")
    s.set_defaults(func=cmd_sweep)


def report_main(argv=None) -> int:
    """``python -m vga_fmu.sweep.report SWEEP_CSV [SWEEP_YAML]``: the map's Markdown table on stdout."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not 1 <= len(argv) <= 2:
        print("usage: python -m vga_fmu.sweep.report SWEEP_CSV [SWEEP_YAML]", file=sys.stderr)
        return 2
    sweep_file = argv[1] if len(argv) > 1 else map_report.ROOT / "sweeps" / "full_car_map.yaml"
    sys.stdout.write(map_report.map_table(argv[0], sweep_file))
    return 0
