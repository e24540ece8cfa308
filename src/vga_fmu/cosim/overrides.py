"""Overrides: changes applied to a scenario before validation (``--set KEY=VALUE``, a sweep's point).

An override is validated like the file itself, and its problem names the
scenario file and the key it changed, with ``(value set by override '...')``.
"""

from __future__ import annotations

from . import interface as itf
from .problems import Problems
from .yamlread import YamlProblem, loads, short


def parse_sets(items) -> tuple[dict, list[tuple[str, str]]]:
    """``--set key=value`` pairs as overrides; values are read as (safe) YAML.

    Returns the overrides and a list of (key, problem) for the items that
    cannot be read (no ``=``, an empty key, a value that is not plain YAML).
    """
    out, bad = {}, []
    for item in items or []:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            bad.append((short(item), "--set takes KEY=VALUE (e.g. drive.friction=false)"))
            continue
        try:
            out[key] = loads(value)
        except YamlProblem as e:
            bad.append((key, f"cannot read the value {short(value)}: {e.msg}"))
    return out, bad


def apply_overrides(doc: dict, overrides: dict, P: Problems) -> None:
    """Apply ``overrides`` to the merged scenario mapping in place (see :func:`load_scenario`)."""
    comps = doc.get("components") if isinstance(doc.get("components"), dict) else {}
    for key, value in overrides.items():
        where = f"overrides[{short(key)}]"
        if not isinstance(key, str) or "." not in key:
            P.add(where, "an override key is 'component.parameter', '*.parameter', 'inputs.component.input' "
                         "or 'section.key' (e.g. 'simulation.stop_time')")
            continue
        head, rest = key.split(".", 1)
        if head == "inputs":
            doc.setdefault("inputs", {})
            if not isinstance(doc["inputs"], dict):
                doc["inputs"] = {}
            doc["inputs"][rest] = value
            P.override_at(f"inputs.{rest}", key)
        elif head == "*" and rest == "fmi":  # "*.fmi": 3 runs every component's FMI 3.0 build
            for n, c in comps.items():
                if isinstance(c, dict) and isinstance(c.get("fmu"), str) and itf.is_contract(c["fmu"]):
                    c["fmi"] = value
                    P.override_at(f"components.{n}.fmi", key)
        elif head == "*":
            hits = [n for n, c in comps.items() if isinstance(c, dict) and has_parameter(c, rest)]
            if not hits:
                P.add(where, f"no component has a parameter {short(rest)}")
            for n in hits:
                comps[n].setdefault("parameters", {})[rest] = value
                P.override_at(f"components.{n}.parameters.{rest}", key)
        elif head in comps:
            if not isinstance(comps[head], dict):
                continue
            if rest in ("fmu", "step_multiple", "unconnected", "fmi"):
                comps[head][rest] = value
                P.override_at(f"components.{head}.{rest}", key)
            else:
                params = comps[head].setdefault("parameters", {})
                if not isinstance(params, dict):
                    comps[head]["parameters"] = params = {}
                params[rest] = value
                P.override_at(f"components.{head}.parameters.{rest}", key)
        elif head in ("simulation", "record"):
            sec = doc.setdefault(head, {})
            if not isinstance(sec, dict):
                doc[head] = sec = {}
            sec[rest] = value
            P.override_at(f"{head}.{rest}", key)
        else:
            P.add(where, f"{short(head)} is neither a component ({', '.join(comps) or 'none'}) nor one of "
                         "'*', 'inputs', 'simulation', 'record'")


def has_parameter(spec: dict, pname: str) -> bool:
    model = spec.get("fmu")
    if not isinstance(model, str) or not itf.is_contract(model):
        return False
    v = itf.contract_interface(model).variables.get(pname)
    return v is not None and v.causality == "parameter"
