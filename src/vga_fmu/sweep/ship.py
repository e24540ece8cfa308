"""What a point needs, shipped to Dask workers: the scenario's files and FMUs, content-addressed.

A cluster need not share a file system with the machine that runs ``vga-fmu
sweep --dask``. Before the points are submitted, the parent collects the files
the sweep's points read (:func:`needed_files`: the scenario, its wiring and the
tables and FMU files it names, found by loading the scenario as each point
would, plus the contract FMUs the master would use from ``./fmus``); each file
travels once to the cluster as bytes keyed by its SHA-256 (``client.scatter``,
``hash=True``). On a worker, :func:`materialize` writes each blob once into the
worker's cache (``<cache>/blobs/<sha256>``, verified against its hash) and lays
out the files, hard-linked from the blobs, in a tree named by the hash of the
whole manifest (``<cache>/trees/<hash>/...``), at the same places relative to
each other and to the parent's working folder as on the parent: relative paths in
the scenario resolve as there, and the master finds the FMUs in ``./fmus``. The
point then runs with the scenario of that tree and that tree as its working
folder (:func:`run_shipped`). A second sweep with the same files reuses the tree.

The worker cache is ``$VGA_FMU_WORKER_CACHE``, or ``vga-fmu-worker-cache`` in
the temporary folder. The vga_fmu package itself is not shipped: the workers
need it installed (the same version, or the FMUs are rebuilt there).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
import tempfile
import threading
from pathlib import Path

#: the files opened while :func:`needed_files` records (the audit hook appends while this is a list)
_recording: list | None = None
_hook_installed = False
#: one point at a time per worker process may run in a shipped tree (it changes the working folder)
_cwd_lock = threading.Lock()


def _audit(event, args):
    if _recording is not None and event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
        mode = args[1] if len(args) > 1 else "r"
        if not isinstance(mode, str) or not set(mode) & set("wax+"):
            _recording.append(os.fsdecode(args[0]))


@contextlib.contextmanager
def _record_opens():
    """The paths of the files opened for reading in this thread's block (a Python audit hook)."""
    global _recording, _hook_installed
    if not _hook_installed:
        sys.addaudithook(_audit)  # hooks cannot be removed: it records only inside this block
        _hook_installed = True
    _recording = seen = []
    try:
        yield seen
    finally:
        _recording = None


def _outside_python(p: Path) -> bool:
    """A file that is not part of the installed Python, its packages or vga_fmu (those are on the workers)."""
    package = Path(__file__).resolve().parent.parent
    prefixes = {Path(sys.prefix).resolve(), Path(sys.base_prefix).resolve(), package}
    return not any(p == q or q in p.parents for q in prefixes)


def needed_files(sweep) -> tuple[Path, dict[str, Path]]:
    """The files the sweep's points read: (their common folder, {path relative to it: absolute path}).

    The common folder includes the working folder (where the master looks for ``fmus/``). No files for
    a sweep without a scenario.
    """
    if sweep.scenario is None:
        return Path.cwd(), {}
    from ..cosim import ScenarioError, load_scenario
    from ..cosim.locate import locate_fmus

    files: set[Path] = set()
    loaded = []
    seen_overrides = set()
    for p in sweep.points:
        key = json.dumps(p, sort_keys=True)
        if key in seen_overrides:
            continue
        seen_overrides.add(key)
        with _record_opens() as opened:
            try:
                sc = load_scenario(sweep.scenario, overrides=p)
            except ScenarioError:  # the values are not overrides (e.g. power_point's): the scenario as is
                sc = load_scenario(sweep.scenario)
        loaded.append(sc)
        files.update(Path(f).resolve() for f in opened)
    models: set = set()
    for sc in loaded:  # the FMUs, once per set of components (the points mostly share one)
        these = frozenset((c.model, c.contract) for c in sc.components.values())
        if these not in models:
            models.add(these)
            files.update(Path(f).resolve() for f in locate_fmus(sc, build=True).values())
    files = {f for f in files if f.is_file() and _outside_python(f)}
    files.add(Path(sweep.scenario).resolve())
    root = Path(os.path.commonpath([str(f) for f in files] + [str(Path.cwd().resolve())]))
    return root, {str(f.relative_to(root)): f for f in sorted(files)}


def manifest_of(files: dict[str, Path]) -> tuple[dict[str, str], dict[str, bytes]]:
    """({relative path: sha256}, {sha256: bytes}) of the files."""
    manifest, blobs = {}, {}
    for rel, path in files.items():
        data = path.read_bytes()
        sha = hashlib.sha256(data).hexdigest()
        manifest[rel] = sha
        blobs[sha] = data
    return manifest, blobs


def worker_cache() -> Path:
    """The folder of this worker's cache of shipped files."""
    env = os.environ.get("VGA_FMU_WORKER_CACHE")
    return Path(env) if env else Path(tempfile.gettempdir()) / "vga-fmu-worker-cache"


def _write_new(path: Path, data: bytes) -> None:
    """Write ``path`` whole (a temporary file renamed into place); keep an existing one."""
    if path.exists():
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise


def materialize(manifest: dict[str, str], blobs: dict[str, bytes], cache: Path | None = None) -> Path:
    """The tree of the manifest's files in the worker cache (written once; reused if present)."""
    cache = Path(cache) if cache is not None else worker_cache()
    tree_id = hashlib.sha256(json.dumps(manifest, sort_keys=True).encode()).hexdigest()[:32]
    tree = cache / "trees" / tree_id
    if (tree / ".complete").is_file():
        return tree
    for rel, sha in manifest.items():
        blob = cache / "blobs" / sha
        if not blob.is_file():
            data = blobs[sha]
            if hashlib.sha256(data).hexdigest() != sha:
                raise ValueError(f"shipped file {rel}: its content does not match its hash {sha[:12]}")
            _write_new(blob, data)
    build = Path(tempfile.mkdtemp(dir=cache, prefix=f".tree-{tree_id}-"))
    for rel, sha in manifest.items():
        dest = build / rel
        if ".." in Path(rel).parts or Path(rel).is_absolute():
            raise ValueError(f"shipped file {rel!r}: not a plain relative path")
        dest.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.link(cache / "blobs" / sha, dest)
        except OSError:
            dest.write_bytes((cache / "blobs" / sha).read_bytes())
    (build / ".complete").write_text("")
    (cache / "trees").mkdir(parents=True, exist_ok=True)
    try:
        os.rename(build, tree)
    except OSError:  # another worker on this machine made it first
        import shutil

        shutil.rmtree(build, ignore_errors=True)
    return tree


def run_shipped(spec: str, values: dict, scenario_rel: str | None, cwd_rel: str, manifest: dict, blobs: dict):
    """Worker side: lay out the shipped files, then run the point there (see :func:`.spec.run_point`)."""
    from .spec import run_point

    try:
        tree = materialize(manifest, blobs)
    except (OSError, ValueError, KeyError) as e:
        return "error", f"cannot lay out the shipped files on this worker: {type(e).__name__}: {e}"
    with _cwd_lock:
        old = os.getcwd()
        os.chdir(tree / cwd_rel)
        try:
            return run_point(spec, values, str(tree / scenario_rel) if scenario_rel else None)
        finally:
            os.chdir(old)
