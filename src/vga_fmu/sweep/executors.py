"""Where the points run: local worker processes or a Dask distributed cluster.

Both runners have the same small interface (``submit``, ``completed``,
``close``); the engine (:mod:`.engine`) does not know which one it drives.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

from .spec import run_point


def _worker_init(parent: int | None = None):
    """Set up a local worker process: Ctrl-C is the parent's; the worker ends when the parent dies."""
    # Ctrl-C is the parent's to handle: it cancels the sweep and ends the workers
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # the parent ends its workers with SIGTERM
    if parent is not None:
        end_with_parent(parent)


#: seconds between two looks of a worker's watchdog at its parent
WATCHDOG_PERIOD = 0.5


def end_with_parent(parent: int) -> None:
    """End this process when the process ``parent`` dies (kill -9 included).

    On Linux the kernel sends SIGKILL when the parent goes (``prctl(PR_SET_PDEATHSIG)``); everywhere a
    daemon thread also checks every :data:`WATCHDOG_PERIOD` s that the parent still runs and that this
    process was not re-parented, and ends the process if not.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    ppid = os.getppid()
    if ppid != parent and not _alive(parent):  # the parent died before the kernel could be told
        os._exit(1)

    def watch():
        while True:
            time.sleep(WATCHDOG_PERIOD)
            if os.getppid() != ppid or not _alive(parent):
                os._exit(1)

    import threading

    threading.Thread(target=watch, name="vga-fmu-parent-watchdog", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


def default_workers() -> int:
    """Local worker processes by default: the CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class LocalRunner:
    def __init__(self, workers: int):
        self.pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),))

    def submit(self, spec, values, scenario, key):
        return self.pool.submit(run_point, spec, values, scenario)

    def completed(self, futures):
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            yield from done

    def close(self, cancel: bool):
        if not cancel:
            self.pool.shutdown(wait=True)
            return
        # interrupted: drop the queued points and end the running ones now (the
        # pool's own worker processes, by handle) instead of waiting for them
        procs = list(getattr(self.pool, "_processes", {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            if proc.is_alive():
                proc.terminate()
        for proc in procs:
            proc.join(timeout=10)


class DaskAddressError(ValueError):
    """A ``--dask`` value that is not the address of a Dask scheduler."""


#: how long to wait for a Dask scheduler to accept and answer a connection [s]
DASK_CONNECT_TIMEOUT = 30.0


def check_dask_address(address) -> str:
    """``address`` if it reads as a Dask scheduler's address (``scheme://host:port``), else
    :class:`DaskAddressError` saying what to give. Nothing is connected."""
    example = "tcp://HOST:8786 (the address the scheduler prints)"
    if not isinstance(address, str) or not address.strip():
        raise DaskAddressError(f"--dask: empty: give the scheduler's address, e.g. {example}")
    text = address.strip()
    if "://" not in text:
        guess = f"tcp://{text}" + ("" if text.rsplit(":", 1)[-1].isdigit() else ":8786")
        raise DaskAddressError(f"--dask {address!r}: no scheme: give the scheduler's address with its scheme, "
                               f"e.g. {guess}")
    scheme, _, rest = text.partition("://")
    try:
        from distributed.comm import registry

        known = sorted(registry.backends)
    except ImportError:  # no distributed: the runner says so
        known = ["inproc", "tcp", "tls", "ucx", "ws", "wss"]
    if scheme not in known:
        raise DaskAddressError(f"--dask {address!r}: unknown scheme {scheme!r} (Dask knows: {', '.join(known)}); "
                               f"e.g. {example}")
    if scheme in ("tcp", "tls", "ws", "wss"):
        host, sep, port = rest.rpartition(":") if not rest.endswith("]") else (rest, "", "")
        if not sep:
            host, port = rest, ""
        if not host or "/" in host or any(c.isspace() for c in host):
            raise DaskAddressError(f"--dask {address!r}: no host name after {scheme}://; e.g. {example}")
        if sep and not (port.isdigit() and 0 < int(port) < 65536):
            raise DaskAddressError(f"--dask {address!r}: port {port!r} is not a number from 1 to 65535")
    return text


def _connect(address: str, timeout: float):
    """A :class:`distributed.Client` of the scheduler at ``address``, or RuntimeError after ``timeout``
    seconds. Dask's own time-out does not cover a peer that accepts the connection and never answers
    (the handshake waits forever), so the client is made in a thread that is abandoned then."""
    import threading

    from distributed import Client

    box: dict = {}

    def connect():
        try:
            box["client"] = Client(address, timeout=timeout)
        except BaseException as e:  # noqa: BLE001 - reported below, in the caller's thread
            box["error"] = e

    t = threading.Thread(target=connect, name="vga-fmu-dask-connect", daemon=True)
    t.start()
    t.join(timeout + 5.0)
    if t.is_alive():
        raise RuntimeError(f"the Dask scheduler {address} did not answer within {timeout:g} s (is it a Dask "
                           f"scheduler, and reachable?)")
    if "error" in box:
        e = box["error"]
        raise RuntimeError(f"cannot connect to the Dask scheduler {address} (waited up to {timeout:g} s): "
                           f"{type(e).__name__}: {e}") from None
    return box["client"]


class DaskRunner:
    #: how long to wait for the first worker of the cluster [s]
    WORKER_TIMEOUT = 60.0

    def __init__(self, address):
        if hasattr(address, "submit"):
            self.client = address
        else:
            self.client = _connect(check_dask_address(address), DASK_CONNECT_TIMEOUT)
        self.own = not hasattr(address, "submit")
        self.futures = []
        self.shipped = None  # (scenario, working folder, manifest, blobs) once shipped
        try:
            self.client.wait_for_workers(1, timeout=self.WORKER_TIMEOUT)
        except Exception as e:  # noqa: BLE001 - dask raises a timeout error of its own
            where = getattr(self.client.scheduler, "address", address)
            self.close(cancel=False)
            raise RuntimeError(f"no Dask worker joined the scheduler {where} within "
                               f"{self.WORKER_TIMEOUT:g} s ({type(e).__name__})") from None

    def ship(self, sweep) -> None:
        """Send the files the points read to the cluster, once each, keyed by content (:mod:`.ship`)."""
        from .ship import manifest_of, needed_files

        root, files = needed_files(sweep)
        if not files:
            return
        manifest, blobs = manifest_of(files)
        futures = self.client.scatter(blobs)  # {sha256: future}: the Dask keys are the contents' hashes
        scenario_rel = str(Path(sweep.scenario).resolve().relative_to(root))
        cwd_rel = os.path.relpath(Path.cwd().resolve(), root)
        self.shipped = (scenario_rel, cwd_rel, manifest, futures)

    def submit(self, spec, values, scenario, key):
        if self.shipped is not None:
            from .ship import run_shipped

            f = self.client.submit(run_shipped, spec, values, *self.shipped, key=f"vga-fmu-sweep-{key}", pure=False)
        else:
            f = self.client.submit(run_point, spec, values, scenario, key=f"vga-fmu-sweep-{key}", pure=False)
        self.futures.append(f)
        return f

    def completed(self, futures):
        from distributed import as_completed

        yield from as_completed(list(futures))

    def close(self, cancel: bool):
        if cancel and self.futures:
            self.client.cancel(self.futures)
        if self.own:
            self.client.close()
