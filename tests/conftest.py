"""Shared fixtures (the built FMUs, built once per session, only if stale) and the test tiers.

Every test module has one tier, its row in TIERS or (a new FMU's test, which needs no edit here)
its own module-level ``pytestmark = pytest.mark.TIER`` (tests/test_tiers.py holds that each has one):

* ``unit``: the library in process, fast;
* ``fmu``: builds or loads the FMUs (fmpy, fresh processes, hosts), still fast;
* ``e2e``: full scenario runs, sweeps, anything over about 15 s;
* ``campaign``: the fault campaigns.

The default ``python -m pytest`` deselects ``e2e`` and ``campaign`` (pyproject.toml, addopts);
``python -m pytest -m "" -n 0`` runs everything. A slow test in a fast module carries its own
``@pytest.mark.e2e``.

The tests run on parallel workers (pytest-xdist, ``-n auto --dist loadfile`` in pyproject.toml: each
module whole on one worker, so its module fixtures are computed once; ``-n 0`` runs in this process).
Every worker has its own temporary folders; the FMU builds into fmus/ are shared, so the session
fixtures that build them take :func:`build_lock`: each FMU is built by one worker, the others wait and
then find it up to date (a build is atomic anyway, so a test that calls ``build_all`` itself is safe).
"""

import contextlib
import importlib.machinery
import os
import resource
import sys
from pathlib import Path

import pytest

from vga_fmu.fmi.build import build_all
from vga_fmu.fmi.models import FMU_MODULES

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "fmus"

#: the tier of every test module (file stem -> marker)
TIERS = {
    "test_actuator_host_view": "fmu",
    "test_bus_energy": "fmu",
    "test_c_host": "fmu",
    "test_campaign_archives": "campaign",
    "test_campaign_builds": "campaign",
    "test_campaign_check": "campaign",
    "test_campaign_check_limits": "campaign",
    "test_campaign_cli": "campaign",
    "test_campaign_files": "campaign",
    "test_campaign_fmus": "campaign",
    "test_campaign_paths": "campaign",
    "test_campaign_reference": "campaign",
    "test_campaign_scenarios": "campaign",
    "test_campaign_sweeps": "campaign",
    "test_catalogue": "unit",
    "test_check_fatal": "fmu",
    "test_checks": "unit",
    "test_ci_recipes": "fmu",
    "test_cli_conventions": "fmu",
    "test_comfort": "unit",
    "test_compiled": "fmu",
    "test_contract": "fmu",
    "test_control": "unit",
    "test_cosim_run": "fmu",
    "test_cosim_scenario": "fmu",
    "test_cosim_signals": "unit",
    "test_doc_claims": "fmu",
    "test_doc_tables": "unit",
    "test_drive": "unit",
    "test_em_actuator": "fmu",
    "test_expect": "fmu",
    "test_files_safety": "fmu",
    "test_fmi3": "fmu",
    "test_fmi3_builds": "e2e",
    "test_fmu_doc": "fmu",
    "test_fmu_isolation": "fmu",
    "test_fmus": "fmu",
    "test_full_car": "fmu",
    "test_full_car_control": "fmu",
    "test_full_car_host_example": "fmu",
    "test_full_car_scenarios": "unit",
    "test_host_pythons": "e2e",
    "test_hostenv": "fmu",
    "test_install": "e2e",
    "test_junit_targets": "unit",
    "test_kinematics": "unit",
    "test_layers": "unit",
    "test_layout": "fmu",
    "test_libcosim_exit": "fmu",
    "test_loops": "unit",
    "test_paper_figures": "fmu",
    "test_paper_power": "fmu",
    "test_parameter_ranges": "fmu",
    "test_parameters": "unit",
    "test_metric_kinds": "unit",
    "test_plots_style": "unit",
    "test_reach": "fmu",
    "test_readme_commands": "fmu",
    "test_reference": "fmu",
    "test_report": "fmu",
    "test_ride_design": "fmu",
    "test_ride_map": "e2e",
    "test_ride_frontier": "e2e",
    "test_ride_limits": "e2e",
    "test_road": "fmu",
    "test_scenario_safety": "fmu",
    "test_skyhook": "fmu",
    "test_ssp": "fmu",
    "test_ssp_full_car": "fmu",
    "test_standalone": "fmu",
    "test_sweep": "fmu",
    "test_tiers": "unit",
    "test_vehicle": "fmu",
    "test_vehicle_geometry": "unit",
    "test_vehicle_layout": "unit",
    "test_vehicle_scenarios": "unit",
    "test_vga_actuator": "fmu",
}


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Give each test its module's tier (before ``-m`` deselects; a module not in TIERS gets none,
    and tests/test_tiers.py fails naming it)."""
    for item in items:
        tier = TIERS.get(Path(str(item.fspath)).stem)
        if tier is not None:
            item.add_marker(tier)


@pytest.hookimpl(tryfirst=True)
def pytest_warning_recorded(warning_message, when, nodeid, location):
    """On a parallel worker, make a warning whose class the controller cannot import travel as a
    ``UserWarning`` with the class name in its text. The worker sends each warning it records to the
    controller, which imports the warning's class by its module name; an FMU loaded in process warns
    with the classes of its own bundled copy of the package (``StepSizeWarning``, ``ReachWarning`` of a
    module such as ``_vga_fmu_<hash>``, importable by that FMU alone), which would stop the run with an
    INTERNALERROR instead of listing the warning."""
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        return
    cls = type(warning_message.message) if isinstance(warning_message.message, Warning) else None
    for c in {cls, warning_message.category} - {None}:
        top = c.__module__.split(".")[0]  # found on sys.path, as the controller finds it (not in sys.modules)
        importable = (top in sys.builtin_module_names
                      or importlib.machinery.PathFinder.find_spec(top) is not None)
        if not importable:
            name = (cls or warning_message.category).__name__
            warning_message.message = UserWarning(f"{name}: {warning_message.message}")
            warning_message.category = UserWarning
            return


_FMPY_LOGGERS = {}  # logger function -> (its thunk, a callbacks struct): kept alive for the process


@pytest.fixture(scope="session", autouse=True)
def _temporary_folder(tmp_path_factory):
    """This process's temporary files (fmpy's ``extract``, ``tempfile.mkdtemp``, the master's extractions) go
    into a folder of this pytest session, not the system's: the test helpers that extract an FMU to drive it
    (tests/fmuhost.py, ...) do not remove it, and left 1-2 GB of extracted FMUs in /tmp per run of the suite
    (8 MB each with the compiled code for four Pythons). pytest keeps the last three sessions' folders."""
    import tempfile

    saved = tempfile.tempdir
    tempfile.tempdir = str(tmp_path_factory.mktemp("tmp"))
    yield
    tempfile.tempdir = saved


@pytest.fixture(autouse=True)
def _fmpy_log_proxy_restored():
    """After each test, point fmpy's native log proxy back at the process's standing logger.

    fmpy formats FMU log messages in one native proxy that calls one process-wide logger, the last one
    registered (``static s_logger`` of fmpy's logging library, set by ``addLoggerProxy``).
    ``simulate_fmu(logger=f)`` registers a callback made for that call and frees it on return. After
    such a call an FMU logs through a freed callback and the process dies (SIGSEGV: the
    ``simulate_fmu(..., logger=...)`` of tests/test_actuator_host_view.py, then an FMU loaded by
    tests/test_vga_actuator.py in one process). The master registers its logger again at each
    component it opens (vga_fmu.cosim.backends; tests/test_cosim_run.py holds it); a test that loads
    FMUs through fmpy itself does not. So every test starts with the master's logger registered if
    the master has registered it, else fmpy's own, whatever modules ran before it in this process."""
    yield
    fmi2 = sys.modules.get("fmpy.fmi2")
    if fmi2 is None:  # fmpy not loaded: no proxy to restore
        return
    from ctypes import byref

    from fmpy.logging import addLoggerProxy

    backends = sys.modules.get("vga_fmu.cosim.backends")
    master = getattr(backends, "_log_message", None) if getattr(backends, "_CALLBACKS", None) else None
    logger = master or fmi2.printLogMessage
    if logger not in _FMPY_LOGGERS:
        _FMPY_LOGGERS[logger] = (fmi2.fmi2CallbackLoggerTYPE(logger), fmi2.fmi2CallbackFunctions())
    thunk, callbacks = _FMPY_LOGGERS[logger]
    callbacks.logger = thunk
    addLoggerProxy(byref(callbacks))  # s_logger = that logger, through a live thunk


def _cpu() -> float:
    """CPU seconds of this process and of its children waited for (user + system)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """With VGA_FMU_TEST_CPU=FILE, append each test's CPU seconds (setup, call and teardown, with the
    subprocesses it waited for) to FILE: what the test costs on an idle machine, whatever the load."""
    path = os.environ.get("VGA_FMU_TEST_CPU")
    start = _cpu() if path else 0.0
    yield
    if path:
        with open(path, "a", encoding="utf-8") as f:
            f.write(f"{_cpu() - start:.3f} {item.nodeid}\n")


@contextlib.contextmanager
def build_lock(what: str = "fmus", wait: bool = True):
    """Hold an exclusive lock named ``what`` (build/.lock-WHAT, POSIX ``flock``) while building: the
    parallel test workers share the builds into fmus/. Yields whether it holds the lock: ``wait=False``
    gives up at once if another worker holds it. Without ``fcntl`` (Windows) no lock: a build is atomic,
    at worst done twice."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield True
        return
    path = ROOT / "build" / f".lock-{what}"
    path.parent.mkdir(exist_ok=True)
    with open(path, "a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


@pytest.fixture(scope="session")
def fmu_paths() -> dict:
    """Contract name -> path of the built FMU in fmus/ (rebuilt if missing or stale).

    With parallel workers, one compiles the per-step modules (or finds them cached), then each builds
    the FMUs no other worker is building and waits for the rest, which it then finds up to date."""
    quiet = lambda _msg: None  # noqa: E731
    with build_lock("compiled"):
        build_all(FMU_DIR, [], progress=quiet)  # the compiled per-step modules, once
    others = []
    for name in FMU_MODULES:
        with build_lock(name, wait=False) as mine:
            if mine:
                build_all(FMU_DIR, [name], progress=quiet)
            else:
                others.append(name)
    for name in others:
        with build_lock(name):
            build_all(FMU_DIR, [name], progress=quiet)
    return {name: FMU_DIR / f"{name}.fmu" for name in FMU_MODULES}
