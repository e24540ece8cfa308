"""The published contract of each vga-fmu FMU: what a host may rely on, versioned.

A contract (``data/<modelName>.json``, installed with the package) holds what
an FMU of that ``modelName`` promises, whoever built it:

* the interface: every variable with name, type, causality, variability, unit,
  declared min/max, start value and the start values a user may give it
  (``start_rule``), the inputs each output depends on directly (feedthrough),
  the capability flags, the default and the validated communication step;
* the behaviour checks it must pass (:mod:`vga_fmu.contract.behaviour`; which of them apply:
  :func:`checks_for`);
* ``version`` ("MAJOR.MINOR") and ``interface_hash`` (SHA-256 of everything
  above), with the ``history`` of every published (version, hash) pair.

The data is generated from the slave classes (:mod:`vga_fmu.fmi.slave`,
:mod:`vga_fmu.fmi.models`), never typed in, by one command::

    python -m vga_fmu.contract            # show what changed; exit 1 if the data is out of date
    python -m vga_fmu.contract --write    # regenerate; refuses a changed interface without --bump
    python -m vga_fmu.contract --write --bump   # publish changed interfaces under a new version

A changed interface is published only with ``--bump``: MINOR when every
variable of the last version is still there unchanged (additions only),
MAJOR otherwise. A test holds the data against the classes and the builds, and
the hash against the version, so an interface change without a version bump
fails (docs/contract.md, "Versioning").
"""

from __future__ import annotations

import copy
import hashlib
import json
import sys
from importlib import resources
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent / "data"
#: the contract format (the layout of data/<name>.json), not the version of any contract
FORMAT = 1
#: capability flags every contract FMU declares (fmi2 CoSimulation attributes)
CAPABILITIES = {"canHandleVariableCommunicationStepSize": True, "canGetAndSetFMUstate": True,
                "canSerializeFMUstate": True}
#: the keys that are not part of the interface hash (the description is prose, not interface)
_META = ("version", "interface_hash", "history", "format", "description")


def names() -> list[str]:
    """The names of the published contracts (the FMUs' ``modelName``)."""
    pkg = resources.files(__name__) / "data"
    return sorted(p.name[:-5] for p in pkg.iterdir() if p.name.endswith(".json"))


def load(name: str) -> dict:
    """The published contract ``name`` (a ``modelName``), from the package data.

    Raises ``KeyError`` naming the known contracts if there is none.
    """
    if not isinstance(name, str) or name not in names():  # a modelName of '../../x' names no contract
        raise KeyError(f"no contract named {name!r}; known: {', '.join(names())}")
    f = resources.files(__name__) / "data" / f"{name}.json"
    if not f.is_file():
        raise KeyError(f"no contract named {name!r}; known: {', '.join(names())}")
    return json.loads(f.read_text(encoding="utf-8"))


def interface_hash(contract: dict) -> str:
    """SHA-256 of the contract without its version fields (canonical JSON)."""
    body = {k: v for k, v in contract.items() if k not in _META}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()


def _start_rule(row: dict):
    """The start values a user may give the variable: its declared [min, max] if it has one, the
    parameter's validation rule (vga_fmu.parameters) otherwise; None: the start is exact."""
    if row["type"] == "Boolean" or row["causality"] == "output":
        return None
    if row["limits"] is not None:
        return [float(row["limits"][0]), float(row["limits"][1])]
    if row["causality"] == "input":
        return None
    from ..parameters import PARAMETERS

    rule = PARAMETERS[row["name"]].rule
    if isinstance(rule, tuple):
        return [rule[1], None] if rule[0] == "min" else [rule[1], rule[2]]
    return rule  # "positive", "nonnegative" or "any"


def checks_for(name: str, variables: list[dict], validated_step) -> list[str]:
    """The behavioural checks that apply to a contract with these variables (in run order)."""
    by = {v["name"]: v for v in variables}
    ins = [v for v in variables if v["causality"] == "input"]
    actuator = "F_ref" in by and by["F_ref"]["causality"] == "input" and "F_act" in by \
        and by["F_act"]["causality"] == "output"
    out = []
    if actuator and "start_at_equilibrium" in by:
        out.append("static_hold")
    if actuator and "alpha" in by:  # the VGA: the paper's Fig. 11 case
        out.append("fig11_tracking")
    out.append("finite_outputs")
    if "P_elec" in by and "E_elec" in by and "start_at_equilibrium" in by:  # P_elec: mean over the step
        out.append("energy_balance")
    if validated_step is not None:
        out.append("step_warning")
    if any(v["min"] is not None for v in ins):
        out.append("input_range")
    out += ["state_restore", "reset", "two_instances"]
    if actuator and "alpha" in by:
        out.append("step_cost")
    return out


def generate(name: str) -> dict:
    """The contract of contract FMU ``name``, from its slave class (without the version fields)."""
    from ..fmi.models import slave_class

    cls = slave_class(name)
    variables = []
    for row in cls.interface():
        v = {"name": row["name"], "type": row["type"], "causality": row["causality"],
             "variability": row["variability"], "unit": row["unit"],
             "min": None if row["limits"] is None else float(row["limits"][0]),
             "max": None if row["limits"] is None else float(row["limits"][1]),
             "start": row["start"], "start_rule": _start_rule(row)}
        if row["causality"] == "output":
            v["depends_on"] = list(row["dependencies"])
        variables.append(v)
    return {
        "modelName": name,
        "fmiVersion": "2.0",
        "kind": "CoSimulation",
        "description": cls.__doc__.strip().splitlines()[0],
        "capabilities": dict(CAPABILITIES),
        "default_step": float(cls.DEFAULT_STEP),
        "validated_step": None if cls.H_VALIDATED is None else float(cls.H_VALIDATED),
        "variables": variables,
        "behaviour": checks_for(name, variables, cls.H_VALIDATED),
    }


def built_claim(name: str) -> dict:
    """The contract a build of ``name`` claims (recorded in its model description): the published
    version, with the hash of the interface as built; if that is not the published one (the
    interface changed and the contract was not regenerated), the version gets ``+unpublished``."""
    published = load(name)
    built = dict(published, interface_hash=interface_hash(generate(name)))
    if built["interface_hash"] != published["interface_hash"]:
        built["version"] = published["version"] + "+unpublished"
    return built


def bump_level(old: dict, new: dict) -> str:
    """``"minor"`` if every variable of ``old`` is in ``new`` unchanged and nothing else but added
    variables and checks changed, else ``"major"``."""
    new_vars = {v["name"]: v for v in new["variables"]}
    if any(new_vars.get(v["name"]) != v for v in old["variables"]):
        return "major"
    rest = ("variables", "behaviour")
    if {k: v for k, v in old.items() if k not in _META + rest} != \
            {k: v for k, v in new.items() if k not in _META + rest}:
        return "major"
    return "minor" if set(old.get("behaviour", ())) <= set(new["behaviour"]) else "major"


def _next_version(version: str, level: str) -> str:
    major, minor = (int(x) for x in version.split("."))
    return f"{major + 1}.0" if level == "major" else f"{major}.{minor + 1}"


def publish(new: dict, old: dict | None, bump: bool) -> tuple[dict, str]:
    """``new`` with its version fields, and what happened (one line).

    Unchanged interface: the old version. Changed: a new version if ``bump``,
    else ``ValueError`` (an interface change must be published deliberately).
    """
    h = interface_hash(new)
    out = copy.deepcopy(new)
    out["format"] = FORMAT
    if old is None:
        out.update(version="1.0", interface_hash=h, history=[{"version": "1.0", "interface_hash": h}])
        return out, "new contract, version 1.0"
    if old.get("interface_hash") == h:
        out.update(version=old["version"], interface_hash=h, history=old["history"])
        return out, f"unchanged, version {old['version']}"
    level = bump_level(old, new)
    if not bump:
        raise ValueError(f"{new['modelName']}: the interface changed (a {level} change: {_diff(old, new)}); "
                         "publish it with --bump")
    version = _next_version(old["version"], level)
    out.update(version=version, interface_hash=h,
               history=old["history"] + [{"version": version, "interface_hash": h}])
    return out, f"{level} change ({_diff(old, new)}): version {old['version']} -> {version}"


def _diff(old: dict, new: dict) -> str:
    """What changed between two contracts, in a few words."""
    o = {v["name"]: v for v in old["variables"]}
    n = {v["name"]: v for v in new["variables"]}
    parts = []
    if set(n) - set(o):
        parts.append("added " + ", ".join(sorted(set(n) - set(o))))
    if set(o) - set(n):
        parts.append("removed " + ", ".join(sorted(set(o) - set(n))))
    changed = sorted(k for k in set(o) & set(n) if o[k] != n[k])
    if changed:
        parts.append("changed " + ", ".join(
            f"{k}.{f}" for k in changed for f in sorted(set(o[k]) | set(n[k])) if o[k].get(f) != n[k].get(f)))
    others = sorted(k for k in set(old) | set(new) if k not in _META + ("variables",) and old.get(k) != new.get(k))
    if others:
        parts.append("changed " + ", ".join(others))
    return "; ".join(parts) or "no difference"


def contract_text(contract: dict) -> str:
    """A contract as the text of its data file (what ``python -m vga_fmu.contract --write`` writes)."""
    return json.dumps(contract, indent=1, allow_nan=False) + "\n"


if __name__ == "__main__":  # its command line: vga_fmu.cli.contract
    from vga_fmu.cli.contract import main

    sys.exit(main())
