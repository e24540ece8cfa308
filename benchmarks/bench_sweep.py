#!/usr/bin/env python3
"""Wall time of the full Fig. 12 sweep (sweeps/fig12_power.yaml) with local worker processes.

    python benchmarks/bench_sweep.py [--workers N] [--dask ADDRESS] [--out DIR]

Runs every point afresh (an empty cache folder: a temporary one unless --out
is given) and prints the wall time, the number of co-simulations, the
simulated seconds they add up to and the aggregate real-time factor.
Target: under 2 minutes on the 2-core machine with local processes.
The FMUs are built (if stale) before the clock starts.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 120.0


def main(argv=None) -> int:
    from vga_fmu import sweep as S
    from vga_fmu.analysis import power
    from vga_fmu.fmi.build import build_all

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-w", "--workers", type=int, default=None, help="local worker processes (default: CPUs)")
    ap.add_argument("--dask", default=None, help="Dask scheduler address instead of local processes")
    ap.add_argument("--out", default=None, help="output folder (must not hold a cache; default: temporary)")
    args = ap.parse_args(argv)

    os.chdir(ROOT)  # the scenario, sweep and fmus/ of this checkout
    build_all(ROOT / "fmus", progress=lambda _m: None)
    sw = power.fig12_sweep(ROOT / "sweeps" / "fig12_power.yaml")
    simulated = sum(power.window(float(p["f_Hz"]), float(p.get("settle_s", power.SETTLE_S)),
                                 float(p.get("min_measure_s", power.MIN_MEASURE_S)))[1] for p in sw.points)
    workers = args.workers or S.default_workers()
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        if (out / "cache").exists() and any((out / "cache").iterdir()):
            print(f"{out}/cache is not empty: the benchmark needs a fresh folder", file=sys.stderr)
            return 2
        t0 = time.perf_counter()
        res = S.run(sw, out, workers=workers, dask=args.dask)
        wall = time.perf_counter() - t0
    where = f"Dask {args.dask}" if args.dask else f"{workers} local worker process(es)"
    print(f"Fig. 12 sweep: {len(sw.points)} co-simulations ({simulated:.1f} simulated s) on {where}")
    print(f"wall time: {wall:.1f} s (target < {TARGET_S:.0f} s: {'met' if wall < TARGET_S else 'NOT met'})")
    print(f"aggregate real-time factor: {simulated / wall:.2f} simulated s per wall s "
          f"({simulated / wall / max(1, workers if not args.dask else 1):.2f} per worker)")
    print(f"points run: {res.computed}, from cache: {res.cached}, failed: {len(res.errors)}; "
          f"cpus: {os.cpu_count()}, python {sys.version.split()[0]}")
    return 1 if res.errors else 0


if __name__ == "__main__":
    sys.exit(main())
