"""The FMI version the bundled slave classes implement: one definition, two targets.

The twelve FMU definitions (:mod:`vga_fmu.fmi.models`) and their shared base
:class:`vga_fmu.fmi.slave.VgaSlave` import their FMI layer from here only. In the
source tree, and in every FMI 2.0 build, :data:`FMI_VERSION` is 2 and the layer is
pythonfmu 0.7 (``fmi2SetReal`` calls ``set_real``). The FMI 3.0 build
(:mod:`vga_fmu.fmi.build`, ``fmi=3``) bundles the same sources with this one line set to 3,
and the layer is pythonfmu3 (``fmi3SetFloat64`` calls ``set_float64``, an alias of
``set_real`` in ``VgaSlave``); so the variable list, the checks and the physics
exist once. The two bundles differ in this file only, hence have different build
ids and private package names, and FMI 2.0 and 3.0 FMUs run side by side in one
process (docs/vehicle-integration.md, "FMI 3.0 builds").

The names exported are the same for both: ``SlaveBase``, ``Real`` (FMI 3:
``Float64``), ``Boolean``, ``Causality``, ``Variability``, ``Status``; their
members used here (``input``, ``parameter``, ``output``; ``continuous``, ``fixed``,
``tunable``; ``ok``, ``warning``, ``error``) have the same names and codes in both.
"""

#: 2 or 3; the FMI 3.0 build writes 3 here in its staged copy (vga_fmu.fmi.build.FmiTarget.stage)
FMI_VERSION = 2

if FMI_VERSION == 3:
    from pythonfmu3 import Boolean, Fmi3Slave as SlaveBase, Float64 as Real
    from pythonfmu3.enums import Fmi3Causality as Causality, Fmi3Status as Status
    from pythonfmu3.enums import Fmi3Variability as Variability
else:
    from pythonfmu import Boolean, Fmi2Slave as SlaveBase, Real
    from pythonfmu.enums import Fmi2Causality as Causality, Fmi2Status as Status
    from pythonfmu.enums import Fmi2Variability as Variability

__all__ = ["FMI_VERSION", "SlaveBase", "Real", "Boolean", "Causality", "Variability", "Status"]
