"""The registry of the FMUs, found in this package: every module ``*_fmu.py`` here is an FMU script
that defines one :class:`~vga_fmu.fmi.slave.VgaSlave` subclass, whose name is the FMU's contract name
(``modelName``). Nothing to register by hand: a new FMU is its module.

Each module has a unique name (pythonfmu loads every FMU's script into one shared ``sys.modules``)
and holds one thin class over the library. The builds, the contracts, docs/fmus.md and the tests
that go over every FMU take the names from :data:`FMU_MODULES`, in the order of the classes'
``ORDER`` (then by name): the five components of the actuator, the whole actuator, and six for
vehicle integration. :data:`FMU_MODULES` is found on first use (importing the modules: each may declare
its new parameters and signals, :func:`vga_fmu.parameters.declare_parameter`,
:func:`vga_fmu.fmi.units.declare_signal`), so importing one FMU script imports no other.
"""

import importlib
import pkgutil

#: the file name ending of an FMU script in this package
SUFFIX = "_fmu"

_found: dict | None = None
_finding = False


def discover() -> dict:
    """Contract name -> module of the FMU script, for every ``*_fmu`` module of this package (its
    ``__path__``), ordered by the slave classes' ``ORDER``, then by name.

    Raises
    ------
    ImportError
        naming the module that defines no or several VgaSlave subclasses, or two modules that define
        FMUs of one name (and whatever importing a module raises: a clash of declared names, ...).
    """
    global _finding
    from ..slave import VgaSlave

    if _finding:
        raise ImportError(f"{__name__}.FMU_MODULES used while the FMU scripts are being imported (an FMU "
                          "script must not import the registry, the builder or the catalogue at module level)")
    _finding = True
    try:
        found, where = [], {}
        for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
            if not info.name.endswith(SUFFIX) or info.ispkg:
                continue
            module = importlib.import_module(f"{__name__}.{info.name}")
            classes = sorted(c.__name__ for c in vars(module).values() if isinstance(c, type)
                             and issubclass(c, VgaSlave) and c is not VgaSlave and c.__module__ == module.__name__)
            if len(classes) != 1:
                raise ImportError(f"{module.__file__}: an FMU script defines exactly one VgaSlave subclass "
                                  f"(named after the FMU), not {len(classes)}: {', '.join(classes) or 'none'}")
            name = classes[0]
            if name in where:
                raise ImportError(f"two FMU scripts define the FMU {name}: {where[name]} and {info.name}")
            where[name] = info.name
            undeclared(getattr(module, name), module.__file__)
            found.append((getattr(module, name).ORDER, name, info.name))
    finally:
        _finding = False
    return {name: module for _, name, module in sorted(found)}


def undeclared(cls, where: str) -> None:
    """Refuse a slave class whose interface uses a name or unit that no table holds and nothing
    declared, naming ``where`` and the declaration it needs.

    Raises
    ------
    ImportError
        listing each undeclared signal, parameter, input range or unit.
    """
    from ...parameters import PARAMETERS
    from ..units import BASE_UNITS, INPUT_RANGES, SIGNALS

    missing = [f"signal {n!r} (declare_signal)" for n in [i[0] for i in cls.INPUTS] + [o[0] for o in cls.OUTPUTS]
               if n not in SIGNALS]
    missing += [f"input range of {n!r} (declare_signal(..., input_range))" for n, _, lim in cls.INPUTS
                if lim is None and n in SIGNALS and n not in INPUT_RANGES]
    missing += [f"parameter {n!r} (declare_parameter)" for n in cls.PARAMETERS if n not in PARAMETERS]
    units = {SIGNALS[n][0] for n in [i[0] for i in cls.INPUTS] + [o[0] for o in cls.OUTPUTS] if n in SIGNALS}
    units |= {PARAMETERS[n].unit for n in cls.PARAMETERS if n in PARAMETERS}
    missing += [f"unit {u!r} (declare_unit)" for u in sorted(units - set(BASE_UNITS))]
    if missing:
        raise ImportError(f"{where}: {cls.__name__} uses names no table holds: {'; '.join(missing)} "
                          "(vga_fmu.parameters, vga_fmu.fmi.units; CONTRIBUTING.md, \"Adding an FMU\")")


def __getattr__(attr):
    global _found
    if attr == "FMU_MODULES":  # contract name -> module of the FMU script (discover), found once
        if _found is None:
            _found = discover()
        return _found
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")


def slave_class(name: str):
    """The slave class of contract FMU ``name``."""
    module = importlib.import_module(f"{__name__}.{__getattr__('FMU_MODULES')[name]}")
    return getattr(module, name)
