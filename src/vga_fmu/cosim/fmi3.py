"""FMI 3.0 components in the master: fmpy's ``FMU3Slave`` behind the component interface.

A scenario runs a contract component's FMI 3.0 build with ``fmi: 3`` on the component
(or ``--set '*.fmi=3'`` for all); an FMU file given by path runs as the version its
model description says. FMI 2.0 and 3.0 components mix freely in one scenario
(docs/scenarios.md, "FMI 3.0 components").

:class:`Fmu3Component` implements :class:`~vga_fmu.cosim.component.Component` as the peer
of the FMI 2.0 :class:`~vga_fmu.cosim.backends.FmuComponent` (both share the FMI call code of
:class:`~vga_fmu.cosim.backends.FmiComponent`) with the FMI 3.0 life cycle
(``fmi3InstantiateCoSimulation`` with a logger of its own per instance, parameters set before ``fmi3EnterInitializationMode``, which takes start and stop
time; no event mode, no early return) and the raw ``fmi3SetFloat64`` /
``fmi3GetFloat64`` / ``fmi3DoStep`` in the same hot paths: set all inputs, get the
outputs owed, step, one call each. The status codes are the same as FMI 2.0's (ok,
warning, discard, error, fatal), so a refused step stops the run with the same
:class:`~vga_fmu.cosim.component.CosimError` and the FMU's logged reason.
"""

from __future__ import annotations

import ctypes
import zipfile
from xml.etree.ElementTree import fromstring

from .backends import FmiComponent


def fmi_version(path) -> int | None:
    """2 or 3 from the ``fmiVersion`` of the FMU at ``path``; None if it cannot be read (the FMI 2.0
    path then reports what is wrong, as before)."""
    try:
        with zipfile.ZipFile(path) as z:
            head = z.read("modelDescription.xml")
        version = fromstring(head).get("fmiVersion", "")
    except (OSError, KeyError, zipfile.BadZipFile, SyntaxError):
        return None
    return 3 if version.startswith("3.") else 2 if version.startswith("2.") else None


class Fmu3Component(FmiComponent):
    """One FMI 3.0 co-simulation instance through fmpy (see the module docstring)."""

    fmi = 3
    SET, GET, STEP = "fmi3SetFloat64", "fmi3GetFloat64", "fmi3DoStep"

    def open(self, stop_time: float) -> None:
        from fmpy.fmi3 import FMU3Slave

        md = self.unpack()  # checked and extracted as an FMI 2.0 FMU is
        fmu = FMU3Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=self.name)
        messages = self.messages

        def log(_env, _status, _category, message):  # FMI 3.0 names no instance: one logger each
            messages.append(message.decode("utf-8", "replace") if message else "")

        self.instantiate(fmu, f"{self.model} (FMI 3.0)", loggingOn=True, logMessage=log)
        self.initialize(("enterInitializationMode", fmu.enterInitializationMode, None, 0.0, stop_time),
                        ("exitInitializationMode", fmu.exitInitializationMode))

    def set_values(self, params: dict) -> None:
        for name, value in params.items():
            vr, typ = [self.vr[name]], self.types[name]
            if typ == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            elif typ.startswith(("Int", "UInt")):
                getattr(self.fmu, f"set{typ}")(vr, [int(value)])
            else:
                self.fmu.setFloat64(vr, [float(value)])

    def raw_calls(self, raw):
        """fmpy's raw FMI 3.0 functions in the call shapes of the shared hot paths (a
        scalar Float64 per value reference, so the value count is the reference count)."""
        set3, get3, step3 = raw["fmi3SetFloat64"], raw["fmi3GetFloat64"], raw["fmi3DoStep"]
        flags = [ctypes.c_bool() for _ in range(3)]
        last = ctypes.c_double()
        event, terminate, early = (ctypes.byref(f) for f in flags)
        last_ref = ctypes.byref(last)

        def set_float64(c, vrs, n, values):
            return set3(c, vrs, n, values, n)

        def get_float64(c, vrs, n, values):
            return get3(c, vrs, n, values, n)

        def do_step(c, t, h, no_prior):
            return step3(c, t, h, no_prior, event, terminate, early, last_ref)

        return set_float64, get_float64, do_step
