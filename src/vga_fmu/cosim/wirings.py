"""Reading scenario and wiring files, merging a wiring into a scenario, and where paths are relative to.

A wiring (built-in: ``wiring: actuator``, or a file) gives components,
connections and default inputs; the scenario's entries are merged over them.
Every key remembers the file that gave it (:meth:`Problems.file_for`), so
that a problem names the file to edit and a relative path (``fmu:``, a table
``file:``) is read relative to the file that names it. Keys of a *built-in*
wiring are not the user's to edit: problems with them name the scenario file
(connections of a built-in wiring are reported as ``wiring.connections[i]``).
"""

from __future__ import annotations

from pathlib import Path

from .problems import Problems
from .spec import NAME_PATTERN, WIRING_DIR, WIRING_SECTIONS
from .yamlread import YamlProblem, read


def read_wiring_yaml(path: Path, P: Problems, where: str):
    """The top-level mapping of the YAML file ``path``, or None with a problem (never raises)."""
    try:
        doc = read(path)
    except OSError as e:
        P.add(where, f"cannot read {path}: {e.strerror or e}", file=str(path))
        return None
    except YamlProblem as e:
        P.add(e.path, e.msg, file=str(path))
        return None
    if not isinstance(doc, dict):
        P.add("(document)", "must be a YAML mapping (key: value) at the top level", file=str(path))
        return None
    return doc


def resolve_wiring(ref: str, base_dir: Path | None) -> Path:
    """The file of wiring ``ref``: a built-in name (``actuator``) or a path."""
    if NAME_PATTERN.match(ref) and (WIRING_DIR / f"{ref}.yaml").is_file():
        return WIRING_DIR / f"{ref}.yaml"
    p = Path(ref)
    if not p.is_absolute() and base_dir is not None:
        p = base_dir / p
    return p


def builtin_wirings() -> list[str]:
    return sorted(p.stem for p in WIRING_DIR.glob("*.yaml"))


def is_builtin(wpath: Path) -> bool:
    try:
        return wpath.resolve().parent == WIRING_DIR
    except OSError:
        return False


def merge_wiring(doc: dict, wdoc: dict, wfile: str, P: Problems, builtin: bool = False) -> dict:
    """The scenario with the wiring's components, connections and inputs merged in.

    Components: the scenario's entry for a component of the wiring updates it
    key by key (``parameters`` merged). Connections: the wiring's come first.
    Inputs: the scenario's replace the wiring's default for the same input.
    Each merged key is recorded with the file that gave it (the scenario's for
    a built-in wiring's keys).
    """
    own = P.default_file
    wf = own if builtin else wfile  # the file named for the wiring's keys
    for k in wdoc:
        if k not in WIRING_SECTIONS:
            P.add(str(k)[:80], f"unknown key (a wiring file takes: {', '.join(WIRING_SECTIONS)})", file=wfile)
    merged = dict(doc)
    wcomps = wdoc.get("components") or {}
    scomps = doc.get("components") or {}
    if not isinstance(wcomps, dict):
        P.add("components", "must be a mapping of component name -> {fmu: ...}", file=wfile)
        wcomps = {}
    if isinstance(scomps, dict):
        comps = {}
        for name, spec in wcomps.items():
            P.file_for(f"components.{name}", wf)
            comps[name] = dict(spec) if isinstance(spec, dict) else spec
            if isinstance(spec, dict) and isinstance(spec.get("parameters"), dict):
                for p in spec["parameters"]:
                    P.file_for(f"components.{name}.parameters.{p}", wf)
        for name, spec in scomps.items():
            if name in comps and isinstance(comps[name], dict) and isinstance(spec, dict):
                base = comps[name]
                for k, v in spec.items():
                    P.file_for(f"components.{name}.{k}", own)
                    if k == "parameters" and isinstance(v, dict) and isinstance(base.get(k), dict):
                        base[k] = {**base[k], **v}
                        for p in v:
                            P.file_for(f"components.{name}.parameters.{p}", own)
                    else:
                        base[k] = v
            else:
                P.file_for(f"components.{name}", own)
                comps[name] = spec
        merged["components"] = comps
    wconns = wdoc.get("connections") or []
    if not isinstance(wconns, list):
        P.add("connections", "must be a list", file=wfile)
        wconns = []
    label = "wiring.connections" if builtin else "connections"
    merged["_connections"] = [(wf, label, i, c) for i, c in enumerate(wconns)]
    winputs = wdoc.get("inputs") or {}
    if not isinstance(winputs, dict):
        P.add("inputs", "must be a mapping of component.input -> signal", file=wfile)
        winputs = {}
    sinputs = doc.get("inputs") or {}
    if isinstance(sinputs, dict):
        for k in winputs:
            P.file_for(f"inputs.{k}", wf)
        for k in sinputs:
            P.file_for(f"inputs.{k}", own)
        merged["inputs"] = {**winputs, **sinputs}
    return merged


def dir_of(P: Problems, path, file_dirs, base) -> Path:
    """The folder that a relative path at key ``path`` is relative to: that of the file naming it."""
    return file_dirs.get(P.file_of(path), base)
