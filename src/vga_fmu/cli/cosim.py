"""The master's commands of ``vga-fmu``: ``run``, ``validate``, ``info``, over :mod:`vga_fmu.cosim`.

Exit codes: 0 done (every expectation of the ``expect`` section held), 1 the
run failed (a component refused a call, the results could not be written) or
an expectation failed (the results are written whole all the same), 2 the scenario or the output folder is refused (nothing
was loaded), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM): every FMU
freed, no results written.
"""

from __future__ import annotations

import sys
from pathlib import Path


from ..cosim.clitools import Progress, interruptible, log_once, parse_sets, print_metrics, rtf_text, verbose_lines


def cmd_run(args) -> int:
    return interruptible("run", lambda: _run(args), ", no results written")


def _run(args) -> int:
    from ..cosim import CosimError, ScenarioError, load_scenario, run_scenario
    from ..cosim.outdir import OutputError, check_out_dir

    try:
        overrides = parse_sets(args.set, args.scenario)
        sc = load_scenario(args.scenario, overrides=overrides, backend=args.backend)
    except ScenarioError as e:
        print(e, file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("results") / sc.name
    try:
        check_out_dir(out)  # before anything runs (run_scenario checks again)
    except OutputError as e:
        print(f"vga-fmu run: {args.scenario}: --out: {e}", file=sys.stderr)
        return 2
    progress = None if args.quiet else Progress(sc.name, sc.stop_time)
    try:
        res = run_scenario(sc, backend=args.backend, out_dir=out, fmu_dir=args.fmu_dir,
                           plots=not args.no_plots, progress=progress,
                           log=None if args.quiet else log_once(code=False))
    except ScenarioError as e:
        print(e, file=sys.stderr)
        return 2
    except CosimError as e:
        print(f"vga-fmu run: {sc.name} stopped: {e}", file=sys.stderr)
        print("no results written", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"vga-fmu run: {args.scenario}: cannot write the results to {out}: {e.strerror or e}",
              file=sys.stderr)
        return 1
    except ValueError as e:
        print(f"vga-fmu run: {args.scenario}: {e}", file=sys.stderr)
        return 2
    s = res.summary
    print(f"{sc.name}: {s['backend']} backend, {s['algorithm']}, step {sc.step:g} s, "
          f"stop {sc.stop_time:g} s, {rtf_text(s['real_time_factor'])}")
    print(f"  per-step code: {s['provenance']['per_step_code']}")
    if getattr(args, "verbose", False):
        for line in verbose_lines(s):
            print(line)
    print_metrics(res.metrics, s["metric_definitions"], verbose=getattr(args, "verbose", False))
    print(f"wrote {', '.join(str(f) for f in res.files)}")
    return _report_expectations(res.expectations)


def _report_expectations(results) -> int:
    """Print each expectation (``vga_fmu.checks`` lines) and a summary line; the exit status."""
    from ..checks import exit_status, format_line, summary_line

    if not results:
        return 0
    print("expectations:")
    from ..report import joules_text

    for r in results:
        print(f"  {joules_text(format_line(r))}")
    print(f"  {summary_line(results)}")
    return exit_status(results)


def cmd_validate(args) -> int:
    """Check each scenario under ``args.scenarios`` (files, folders of them); exit 2 if any is refused."""
    from ..cosim.suite import collect

    files, bad = collect(args.scenarios)
    for rep in bad:
        for r in rep.results:
            print(r.message, file=sys.stderr)
    status = 2 if bad else 0
    for f in files:
        status = max(status, _validate_one(str(f), args))
    return status


def _validate_one(path: str, args) -> int:
    from ..cosim import ScenarioError, load_scenario
    from ..cosim.algorithm import connection_delays, order_components

    try:
        sc = load_scenario(path, overrides=parse_sets(args.set, path), backend=args.backend)
    except ScenarioError as e:
        print(e, file=sys.stderr)
        return 2
    order = list(sc.components) if sc.algorithm != "gauss-seidel" else order_components(sc.components,
                                                                                  sc.connections)
    rates = ", ".join(f"{n} x{c.step_multiple}" for n, c in sc.components.items() if c.step_multiple > 1)
    print(f"{path}: OK: scenario {sc.name!r}, {len(sc.components)} components, "
          f"{len(sc.connections)} connections, {len(sc.inputs)} input signals, {len(sc.events)} events")
    if args.quiet:
        return 0
    print(f"  {sc.algorithm}: {' -> '.join(order)}; step {sc.step:g} s"
          + (f" (multi-rate: {rates})" if rates else "") + f", {sc.n_steps} steps to {sc.stop_time:g} s")
    delays = set(connection_delays(sc).values())
    print(f"  connection delays: {', '.join(sorted(delays)) or 'none'}")
    print(f"  records {len(sc.record)} variables every {sc.record_interval * sc.step:g} s; "
          f"{len(sc.metrics)} metrics, {len(sc.expectations)} expectations, {len(sc.plots)} plots")
    return 0


def cmd_info(args) -> int:
    from ..cosim import interface as itf

    ref = args.fmu
    source = ref
    try:
        if ref.lower().endswith(".fmu") or Path(ref).is_file():
            iface = itf.fmu_interface(ref)
        elif itf.is_contract(ref):
            built = Path(args.fmu_dir or "fmus") / f"{ref}.fmu"
            if built.is_file():
                iface, source = itf.fmu_interface(built), str(built)
                iface.contract = True
            else:
                iface, source = itf.contract_interface(ref), f"{ref} (slave class; not built)"
        else:
            print(f"vga-fmu info: {ref!r} is neither an .fmu file nor a contract name "
                  f"({', '.join(itf.contract_names())})", file=sys.stderr)
            return 2
    except ValueError as e:
        print(f"vga-fmu info: {e}", file=sys.stderr)
        return 2
    print(f"{source}")
    if iface.description:
        print(f"  {iface.description}")
    from .. import compiled

    if Path(source).is_file():
        print(f"  per-step code: {compiled.fmu_status(source)}")
    else:
        built = Path(args.fmu_dir or "fmus") / f"{ref}.fmu"
        print(f"  not built yet (no {built}): `vga-fmu build {ref}"
              + (f" -o {args.fmu_dir}" if args.fmu_dir else "") + f"` builds it, {_build_plan()}")
    rows = [("name", "causality", "variability", "type", "unit", "start", "depends on")]
    order = {"input": 0, "output": 1, "parameter": 2}
    for v in sorted(iface.variables.values(), key=lambda v: (order.get(v.causality, 3), v.vr or 0)):
        deps = ""
        if v.causality == "output":
            deps = "all inputs" if v.dependencies is None else (" ".join(v.dependencies) or "- (no feedthrough)")
        rows.append((v.name, v.causality, v.variability, v.type, v.unit or "",
                     "" if v.start is None else str(v.start), deps))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    return 0


def _build_plan() -> str:
    """What ``vga-fmu build`` will do with the per-step code here (vga_fmu.fmi.cython_build)."""
    import importlib.util
    import os
    import shutil

    from ..fmi import cython_build as cb

    mods = ", ".join(cb.MODULES)
    if os.environ.get(cb.ENV_PURE, "") not in ("", "0"):
        return f"with the pure-Python per-step code ({cb.ENV_PURE} is set)"
    version = cb.cython_version()
    if version is None:
        return "with the pure-Python per-step code (Cython is not installed: pip install cython)"
    if (cb.cache_root() / cb.cache_key() / cb.MANIFEST).is_file():
        return f"with the per-step code compiled by Cython {version} (already compiled, cached)"
    if importlib.util.find_spec("setuptools") is None:
        return "with the pure-Python per-step code (the Cython compile needs setuptools: pip install setuptools)"
    cc = os.environ.get("CC", "cc").split()[0]
    if shutil.which(cc) is None:
        return f"with the pure-Python per-step code (no C compiler {cc!r} on PATH)"
    return f"compiling its per-step code ({mods}) with Cython {version} and {cc}"


def add_parser(sub) -> None:
    """Add ``run``, ``validate`` and ``info`` to the ``vga-fmu`` subcommands."""
    r = sub.add_parser("run", help="run a scenario (results.csv, summary.json, plots)")
    r.add_argument("scenario", help="scenario YAML file (docs/scenarios.md)")
    r.add_argument("-o", "--out", help="output folder (default: results/<scenario name>/)")
    add_run_options(r)
    r.set_defaults(func=cmd_run)
    v = sub.add_parser("validate", help="check scenarios (files or folders) without loading any FMU",
                       description="Check each scenario: schema, wiring, signals, metrics; nothing is loaded "
                                   "or run (exit 0 all valid, 2 one is not).")
    v.add_argument("scenarios", nargs="+", metavar="PATH", help="scenario YAML files or folders of them")
    v.add_argument("-b", "--backend", choices=("fmu", "direct"), default="fmu",
                   help="check for this backend: fmu (default) or direct (contract components only)")
    v.add_argument("-s", "--set", action="append", metavar="KEY=VALUE",
                   help="override applied to every scenario, e.g. simulation.stop_time=0.4 (repeatable)")
    v.add_argument("-q", "--quiet", action="store_true", help="one line per scenario")
    v.set_defaults(func=cmd_validate)
    i = sub.add_parser("info", help="variables of an FMU (a path or a contract name)")
    i.add_argument("fmu", help="path to an .fmu, or a contract name such as VgaDrive")
    i.add_argument("--fmu-dir", default=None, help="folder of the contract FMUs (default: ./fmus)")
    i.set_defaults(func=cmd_info)


def add_run_options(p, set_help: str = "override, e.g. drive.friction=false, simulation.stop_time=0.4 "
                                                  "(repeatable)", plots_help: str = "write no PNG plots") -> None:
    """The options of a command that runs scenarios: --backend, --fmu-dir, --set, --no-plots, --quiet."""
    p.add_argument("-b", "--backend", choices=("fmu", "direct"), default="fmu",
                   help="fmu: the FMUs through fmpy (default); direct: the same classes in-process")
    p.add_argument("--fmu-dir", default=None, help="folder of the contract FMUs (default: ./fmus)")
    p.add_argument("-s", "--set", action="append", metavar="KEY=VALUE", help=set_help)
    p.add_argument("--no-plots", action="store_true", help=plots_help)
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress, build or per-step code lines: only the results")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="also each component (its FMU, GUID, rate, parameters), the connections' delays, "
                        "the wall times and what each metric measures")
