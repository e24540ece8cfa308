"""What the master knows of a component before loading it: its variables.

A component is either a vga-fmu contract FMU, named by its contract name
(``VgaDrive``), or any FMI 2.0 co-simulation FMU, named by a path ending in
``.fmu``. Its interface is read without instantiating anything: for a contract
name from the slave class's declared interface (so ``validate`` needs no built
FMU), for a path from the ``modelDescription.xml`` inside the zip.

Output dependencies follow FMI 2.0 ``ModelStructure/Outputs``: an output
listed with ``dependencies=""`` has no direct feedthrough, one listed with
indices depends on those inputs, and one without the attribute (or not
listed) is taken to depend on every input.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

#: Base-unit exponents compared when two unit names differ (FMI 2.0 BaseUnit).
_BASE_FIELDS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset")


@dataclass(frozen=True)
class Variable:
    name: str
    type: str  # Real, Integer, Boolean, String, Enumeration
    causality: str  # input, output, parameter, calculatedParameter, local, independent
    variability: str
    unit: str | None = None
    start: object = None
    vr: int | None = None
    #: for outputs: names of the inputs it depends on directly (None = all inputs)
    dependencies: tuple | None = None
    description: str = ""


@dataclass
class Interface:
    """The variables of one FMU (by name) and its unit definitions."""

    model: str  # contract name or FMU path
    variables: dict[str, Variable]
    base_units: dict[str, tuple] = field(default_factory=dict)
    contract: bool = False
    description: str = ""

    def of(self, causality: str) -> list[Variable]:
        return [v for v in self.variables.values() if v.causality == causality]

    def feedthrough(self, output: str) -> tuple[str, ...]:
        """Inputs that output ``output`` depends on directly."""
        deps = self.variables[output].dependencies
        if deps is None:
            return tuple(v.name for v in self.of("input"))
        return tuple(deps)


def contract_names() -> tuple[str, ...]:
    from ..fmi.models import FMU_MODULES

    return tuple(FMU_MODULES)


def is_contract(model: str) -> bool:
    return model in contract_names()


def contract_interface(name: str) -> Interface:
    """Interface of contract FMU ``name`` from its slave class (nothing built or loaded)."""
    from ..fmi.build import slave_class
    from ..fmi.units import BASE_UNITS

    cls = slave_class(name)
    variables = {}
    for vr, row in enumerate(cls.interface()):
        deps = row.get("dependencies")
        variables[row["name"]] = Variable(
            name=row["name"], type=row["type"], causality=row["causality"],
            variability=row["variability"], unit=row["unit"], start=row["start"], vr=vr,
            dependencies=tuple(deps) if deps is not None else (() if row["causality"] != "output" else None),
        )
    units = {u: tuple(e) for u, e in BASE_UNITS.items()}
    return Interface(name, variables, units, contract=True,
                     description=(cls.__doc__ or "").strip().splitlines()[0])


def fmu_interface(path: str | Path) -> Interface:
    """Interface of the FMI 2.0 or 3.0 co-simulation FMU at ``path`` (reads modelDescription.xml only;
    an FMI 3.0 ``Float64`` is a ``Real`` here, its independent variable ``time`` is left out).

    Raises
    ------
    ValueError
        if the file is missing, not an FMU, not FMI 2.0 or 3.0 or has no co-simulation interface.
    """
    from fmpy import read_model_description

    from ..fmi.archive import check_archive

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no FMU file at {path}")
    check_archive(path)  # member names, sizes, modelIdentifier, entities (an ArchiveError is a ValueError)
    try:
        md = read_model_description(str(path), validate=False)  # reads modelDescription.xml only
    except Exception as e:  # fmpy raises plain exceptions for broken archives / XML
        raise ValueError(f"cannot read the model description of {path}: {e}") from None
    if md.fmiVersion not in ("2.0", "3.0"):
        raise ValueError(f"{path} is an FMI {md.fmiVersion} FMU; the master runs FMI 2.0 and 3.0")
    if md.coSimulation is None:
        raise ValueError(f"{path} has no co-simulation interface (model exchange only)")
    deps = {}
    for u in md.outputs:
        deps[u.variable.name] = None if u.dependencies is None else tuple(d.name for d in u.dependencies)
    variables = {}
    for v in md.modelVariables:
        if v.causality == "independent":  # FMI 3.0's time: not set, not connected
            continue
        unit = v.unit
        if unit is None and v.declaredType is not None:
            unit = getattr(v.declaredType, "unit", None)
        variables[v.name] = Variable(
            # an FMI 3.0 Float64 is a Real here
            name=v.name, type="Real" if v.type == "Float64" else v.type, causality=v.causality,
            variability=v.variability,
            unit=unit, start=v.start, vr=v.valueReference,
            dependencies=deps.get(v.name) if v.causality == "output" else (),
            description=v.description or "",
        )
    units = {}
    for u in md.unitDefinitions:
        b = u.baseUnit
        if b is not None:
            units[u.name] = tuple(getattr(b, f) for f in _BASE_FIELDS)
    return Interface(str(path), variables, units, contract=False, description=md.description or "")


def units_compatible(a: str | None, ia: Interface, b: str | None, ib: Interface) -> bool:
    """True if a value in unit ``a`` (of ``ia``) may feed a variable in unit ``b`` (of ``ib``).

    Equal names are compatible; a missing unit on either side is accepted (FMUs
    that declare no units); different names are compatible only if both
    resolve to the same base units with factor 1 and offset 0 (no conversion is
    applied by the master).
    """
    if a is None or b is None or a == b:
        return True
    ea, eb = ia.base_units.get(a), ib.base_units.get(b)
    if ea is None or eb is None:
        return False
    ea, eb = _normalise(ea), _normalise(eb)
    return ea == eb and ea[-2:] == (1.0, 0.0)


def _normalise(e: tuple) -> tuple:
    """Contract units carry (kg, m, s, A, rad); FMU base units the full FMI tuple."""
    if len(e) == 5:  # vga_fmu.fmi.units.BASE_UNITS order (kg, m, s, A, rad)
        kg, m, s, A, rad = e
        return (kg, m, s, A, 0, 0, 0, rad, 1.0, 0.0)
    return tuple(float(x) if i >= 8 else int(x) for i, x in enumerate(e))
