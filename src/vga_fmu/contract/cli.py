"""``vga-fmu check FMU [FMU ...]`` (its command line: :mod:`vga_fmu.cli.check`): an FMU against its
published contract, as a CI step.

Exit status: 0 when every check passed (or was skipped), 1 when one failed or
could not be carried out (or timed out), 2 when an FMU cannot be checked at all
(no such file, not an FMU, a hostile archive, not FMI 2.0 or 3.0 co-simulation,
no contract of that name) or the command cannot run (a --junit path that is a
folder or a device, --sandbox without bubblewrap). docs/contract.md.

Each FMU is checked in a process of its own (this module run as a script by
:func:`check_in_child`): pythonfmu imports an FMU's script by its module name,
so a second build of the same FMU loaded into one process would silently run
the first one's code; an FMU that crashes its process is reported as an error
naming the check that was running, instead of ending the check of the others;
and an FMU that hangs is stopped. The child reports each check as it starts and
ends (JSON lines in a file of its scratch folder); the parent holds each check
to :data:`CHECK_TIMEOUT` and each FMU to :data:`FMU_TIMEOUT` seconds, kills the
child's process group when one runs out, and removes the scratch folder (the
extracted FMU, the child's TMPDIR) whatever happened. ``--sandbox`` runs the
child under bubblewrap (:func:`sandbox_argv`): the file system read-only but
the scratch folder, no network.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from ..checks import CheckResult
from . import load, names
from .host import FmuFile, NotCheckable

#: default time limits [s]: each check (the interface checks count as one, each behavioural check
#: and the reference comparison as one each), and all the checks of one FMU
CHECK_TIMEOUT = 120.0
FMU_TIMEOUT = 600.0
_POLL = 0.05
#: how long a child that has reported every check may take to end before it is killed [s]
_EXIT_GRACE = 10.0


def check_fmu(path, contract_name: str | None = None, quick: bool = False, reference=None, on_start=None,
              on_result=None, on_contract=None, only=None, on_fatal=None):
    """Check the FMU at ``path`` against its contract.

    Parameters
    ----------
    path : path
        The FMU file.
    contract_name : str, optional
        The contract to hold it to; default: the FMU's ``modelName``.
    quick : bool
        Interface checks only (nothing is run).
    reference : path, optional
        A folder of reference results (``<Model>_in.csv``, ``_ref.csv``, ``_ref.opt``):
        :func:`vga_fmu.reference.check_reference` adds its checks.

    on_start, on_result, on_contract : callables, optional
        ``on_start(check)`` before each check (``interface``, ``behaviour.<name>``,
        ``reference``), ``on_result(results)`` after it, ``on_contract(contract, claimed,
        planned)`` once the contract is known (``planned``: the checks to come).
    only : list of str, optional
        Run only these of the planned checks (names as in ``planned``).
    on_fatal : callable, optional
        ``on_fatal(rest)`` when the FMU returned fmi2Fatal in a check (FMI then allows no further
        call to it in this process): ``rest`` are the planned checks not run; ``check_fmu`` returns
        the results so far. Without it those checks are ``skip``.

    Returns ``(contract, claimed, results)``: the contract dict, the contract
    version the FMU claims (text, or None) and the :class:`CheckResult` list.
    Raises :class:`NotCheckable` when the FMU cannot be checked at all.
    """
    on_start = on_start or (lambda _name: None)
    on_result = on_result or (lambda _results: None)
    from .behaviour import run_checks
    from .interface import check_interface, claimed_contract

    fmu = FmuFile(path)
    try:
        name = contract_name or fmu.md.modelName
        try:
            contract = load(name)
        except KeyError:
            raise NotCheckable(f"{path}: no contract named {name!r} (known: {', '.join(names())}; "
                               "choose one with --contract NAME)") from None
        claim = claimed_contract(fmu.xml)
        claimed = f"{claim.get('name')} {claim.get('version')}" if claim else None
        planned = ["interface"] + ([] if quick else [f"behaviour.{n}" for n in contract["behaviour"]])
        planned += ["reference"] if reference is not None else []
        planned = [c for c in planned if only is None or c in only]
        if on_contract:
            on_contract(contract, claimed, planned)
        results = []
        if "interface" in planned:
            on_start("interface")
            t0 = time.perf_counter()
            results = check_interface(fmu, contract)
            dt = (time.perf_counter() - t0) / max(1, len(results))
            results = [CheckResult(r.name, r.status, r.value, r.bound, r.message, dt) for r in results]
            on_result(results)
        behaviour = [c.split(".", 1)[1] for c in planned if c.startswith("behaviour.")]
        if behaviour and not fmu.fatal:
            results += run_checks(fmu, contract, names=behaviour, on_start=on_start, on_result=on_result)
        if fmu.fatal:  # no further call to this FMU in this process (host.py)
            rest = _not_run(planned, results)
            if on_fatal is not None:
                on_fatal(rest)
                return contract, claimed, results
            return contract, claimed, results + [
                CheckResult(c, "skip", message=f"not run: {fmu.fatal} in an earlier check") for c in rest]
        if "reference" in planned:
            on_start("reference")
            got = _reference_checks(path, reference)
            on_result(got)
            results += got
        return contract, claimed, results
    finally:
        fmu.close()


def _not_run(planned, results) -> list[str]:
    """The checks of ``planned`` that have no result (a check's results are named by it or under it)."""
    done = {r.name for r in results}
    return [c for c in planned if c not in done and not any(n.startswith(c + ".") for n in done)]


def _reference_checks(path, ref_dir) -> list[CheckResult]:
    t0 = time.perf_counter()
    try:
        from ..reference import check_reference
    except ImportError as e:
        return [CheckResult("reference", "error", message=f"reference results cannot be checked: {e}")]
    try:
        return list(check_reference(path, ref_dir))
    except Exception as e:  # the comparison could not be carried out
        return [CheckResult("reference", "error", message=f"{type(e).__name__}: {e}",
                            seconds=time.perf_counter() - t0)]


def sandbox_argv(scratch: str) -> list[str]:
    """The bubblewrap (``bwrap``) prefix that runs a command with the whole file system read-only but
    ``scratch`` (and a private /dev and /proc), no network, in its own PID namespace (everything it
    starts dies with it), in a new session (no access to the terminal). Raises ``OSError`` when
    bwrap is not installed or cannot make its namespaces here."""
    bwrap = shutil.which("bwrap")
    if bwrap is None:
        raise OSError("--sandbox needs bubblewrap (bwrap) on PATH (Debian/Ubuntu: apt-get install bubblewrap)")
    argv = [bwrap, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--bind", scratch, scratch,
            "--unshare-net", "--unshare-pid", "--unshare-ipc", "--unshare-uts", "--die-with-parent",
            "--new-session", "--chdir", os.getcwd(), "--"]
    probe = subprocess.run(argv + ["true"], stdin=subprocess.DEVNULL, capture_output=True, text=True,
                           errors="replace", timeout=60)
    if probe.returncode != 0:
        raise OSError(f"--sandbox: bubblewrap cannot make its namespaces here ({probe.stderr.strip()[-300:]}); "
                      "in a container, allow user namespaces or run the check on the CI host")
    return argv


def _signal_name(rc: int) -> str:
    try:
        return signal.Signals(-rc).name
    except ValueError:
        return f"signal {-rc}"


def _kill_group(proc) -> None:
    """SIGKILL the child's process group (the child and whatever it started that stayed in it)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def check_in_child(path, contract_name=None, quick=False, reference=None, *, check_timeout=CHECK_TIMEOUT,
                   fmu_timeout=FMU_TIMEOUT, sandbox=False):
    """:func:`check_fmu` in a fresh Python process, under the time limits: ``(contract, claimed, results,
    seconds)`` (the contract as its name, version and hash only; the wall time of the child). Raises
    :class:`NotCheckable` as :func:`check_fmu`.

    A check that runs out of time, or during which the child dies (a signal, an exit without a
    report), is an ``error`` naming it; the checks that had not started are ``skip`` (not run).
    The child's scratch folder (TMPDIR, the extracted FMU) is removed on every path."""
    from ..cosim.backends import extraction_root

    scratch = tempfile.mkdtemp(prefix="vga-fmu-check-", dir=extraction_root())
    try:
        return _run_child(path, contract_name, quick, reference, scratch, check_timeout, fmu_timeout, sandbox)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _run_child(path, contract_name, quick, reference, scratch, check_timeout, fmu_timeout, sandbox):
    t0 = time.perf_counter()
    state = {"contract": None, "claimed": None, "planned": None, "results": [], "running": None, "since": t0,
             "done": False, "uncheckable": None, "restart": None, "ended": t0, "base": []}
    only, run = None, 0
    while True:
        # one child, or after a check in which the FMU returned fmi2Fatal (FMI allows no further call to
        # it in that process, and pythonfmu's would crash: host.py) one more for the checks still to run
        state["base"] = list(state["results"])  # the results of the earlier children
        proc, timed_out, log_path = _watch_child(path, contract_name, quick, reference, scratch, check_timeout,
                                                 fmu_timeout, sandbox, only, run, t0, state)
        if state["restart"] is None or timed_out or state["uncheckable"] is not None:
            break
        if state["restart"] == only:  # no check got a result: not restarted again
            state["restart"], state["running"] = None, (only or ["fmu"])[0]
            break
        only, state["restart"], state["running"], run = state["restart"], None, None, run + 1
        if not only:
            state["done"] = state["done"] or time.perf_counter()
            break
    seconds = time.perf_counter() - t0
    if state["uncheckable"] is not None:
        raise NotCheckable(state["uncheckable"])
    results = state["results"]
    if not state["done"]:
        running = state["running"] or "fmu"
        took = time.perf_counter() - state["since"]
        if timed_out:
            msg = f"timed out after {timed_out[0]:g} s ({timed_out[1]}): the FMU's process was killed"
        else:
            with open(log_path, "rb") as f:
                f.seek(max(0, os.path.getsize(f.name) - 4000))
                tail = " | ".join(f.read().decode("utf-8", "replace").strip().splitlines()[-3:])
            rc = proc.returncode
            if sandbox and 128 < rc < 128 + 65:  # bubblewrap exits 128 + N when its child died of signal N
                rc = 128 - rc
            how = f"was killed by {_signal_name(rc)}" if rc < 0 else f"ended with status {rc}"
            msg = f"the check process {how} while {running} ran, before it reported ({tail or 'no output'})"
        results = results + [CheckResult(running, "error", message=msg, seconds=took)]
        rest = [c for c in _not_run(state["planned"] or [], results) if c != running]
        results += [CheckResult(c, "skip", message=f"not run: {running} did not finish") for c in rest]
    contract = state["contract"] or {"modelName": "?", "version": "?", "interface_hash": "?"}
    return contract, state["claimed"], results, seconds


def _watch_child(path, contract_name, quick, reference, scratch, check_timeout, fmu_timeout, sandbox, only, run,
                 t0, state):
    """Start the child number ``run`` (checks ``only``, or all) and read its events into ``state`` until it
    ends or runs out of time: ``(process, timed_out, output log)``."""
    events_path = os.path.join(scratch, f"events{run}.jsonl")
    tmp = os.path.join(scratch, f"tmp{run}" if run else "tmp")
    os.mkdir(tmp)
    argv = [sys.executable, "-m", "vga_fmu.contract.cli", str(path), "--events", events_path]
    argv += (["--contract", contract_name] if contract_name else []) + (["--quick"] if quick else [])
    argv += ["--reference", str(reference)] if reference is not None else []
    argv += ["--only", json.dumps(only)] if only is not None else []
    if sandbox:
        argv = sandbox_argv(scratch) + argv
    env = dict(os.environ, TMPDIR=tmp, TEMP=tmp, TMP=tmp)
    log_path = os.path.join(scratch, f"output{run}.log")
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, env=env,
                                start_new_session=True)
    pos, buf, timed_out = 0, b"", None
    try:
        while True:
            finished = proc.poll() is not None
            pos, buf = _read_events(events_path, pos, buf, state)
            if finished:
                break
            now = time.perf_counter()
            if (state["done"] or state["restart"] is not None) and now - (state["done"] or state["ended"]) > _EXIT_GRACE:
                break  # every check reported; the child does not end (the finally below kills it)
            if now - t0 > fmu_timeout:
                timed_out = (fmu_timeout, "the time limit of one FMU's checks; --fmu-timeout")
            elif state["running"] is not None and now - state["since"] > check_timeout:
                timed_out = (check_timeout, "the time limit of one check; --timeout")
            if timed_out:
                _kill_group(proc)
                proc.wait()
                pos, buf = _read_events(events_path, pos, buf, state)
                break
            time.sleep(_POLL)
    finally:
        _kill_group(proc)  # what the child left behind (a background process holding its output)
        if proc.poll() is None:
            proc.kill()
        proc.wait()
    return proc, timed_out, log_path


def _read_events(path, pos, buf, state):
    """Read the child's new event lines from ``path`` (from byte ``pos``) into ``state``."""
    try:
        with open(path, "rb") as f:
            f.seek(pos)
            data = f.read()
    except FileNotFoundError:
        return pos, buf
    pos += len(data)
    buf += data
    *lines, buf = buf.split(b"\n")
    for line in lines:
        try:
            ev = json.loads(line)
        except ValueError:
            continue
        kind = ev.get("event")
        if kind == "contract":
            state["contract"], state["claimed"] = ev["contract"], ev["claimed"]
            if state["planned"] is None:  # a child for the checks after an fmi2Fatal plans only those
                state["planned"] = ev["planned"]
        elif kind == "start":
            state["running"], state["since"] = ev["check"], time.perf_counter()
        elif kind == "results":
            state["results"] += [CheckResult(**r) for r in ev["results"]]
            state["running"] = None
        elif kind == "uncheckable":
            state["uncheckable"] = ev["message"]
        elif kind == "restart":  # the FMU returned fmi2Fatal: these checks need a fresh process
            state["restart"], state["running"], state["ended"] = ev["rest"], None, time.perf_counter()
        elif kind == "done":  # the results of every check this child ran (after those of earlier children)
            state["done"], state["running"] = time.perf_counter(), None
            state["results"] = state["base"] + [CheckResult(**r) for r in ev["results"]]
    return pos, buf


def run_child(fmu, events, contract=None, quick=False, reference=None, only=None) -> int:
    """The child's side of :func:`check_in_child`: check ``fmu`` against ``contract`` (default: its
    modelName), ``only`` the planned checks named (default: all), reporting each check as a JSON line
    appended to the file ``events``; 0 (what went wrong is in the events)."""
    from dataclasses import asdict

    with open(events, "a", encoding="utf-8") as ev:
        def emit(**kw):
            ev.write(json.dumps(kw, allow_nan=True) + "\n")
            ev.flush()

        def contract_known(contract, claimed, planned):
            emit(event="contract", contract={k: contract[k] for k in ("modelName", "version", "interface_hash")},
                 claimed=claimed, planned=planned)

        def fatal(rest):
            # FMI allows no further call to the FMU in this process, fmi2FreeInstance included, and pythonfmu's
            # would crash at its next instantiation (host.py): the parent runs ``rest`` in a fresh process
            emit(event="restart", rest=rest)
            ev.close()
            os._exit(0)

        emit(event="start", check="fmu")
        try:
            _c, _claimed, results = check_fmu(fmu, contract, quick, reference,
                                              on_start=lambda n: emit(event="start", check=n),
                                              on_result=lambda rs: emit(event="results",
                                                                        results=[asdict(r) for r in rs]),
                                              on_contract=contract_known, only=only, on_fatal=fatal)
        except NotCheckable as e:
            emit(event="uncheckable", message=str(e))
            return 0
        emit(event="done", results=[asdict(r) for r in results])
    return 0


if __name__ == "__main__":  # the child of check_in_child: its command line is vga_fmu.cli.check's
    from vga_fmu.cli.check import child_main

    sys.exit(child_main(sys.argv[1:]))
