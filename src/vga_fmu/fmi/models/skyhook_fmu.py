"""FMU script: Skyhook (suspension controller: static load, skyhook damping and ride-height levelling, bounded).

Law in :mod:`vga_fmu.vehicle.skyhook`, (S1)-(S3). The states, the filtered travel x_f
and the levelling integral F_I, are advanced with the inputs held over the
communication step (exact for held inputs; the filter and the integral are
slow, 0.25 s and 20 s, against steps of 1 ms). F_ref is declared to depend
directly on v_s and travel: on travel it does when T_level = 0 (with
T_level > 0 it acts through x_f).
"""

from ..slave import VgaSlave
from ...parameters import Geometry, group_fields
from ...vehicle.skyhook import Skyhook as SkyhookLaw

_GEOMETRY = group_fields(Geometry)
_LEVEL = ("k_level", "T_level", "ki_level", "F_level_max", "MR")  # (S1)-(S2), after the original parameters


class Skyhook(VgaSlave):
    """Skyhook suspension controller for the variable geometry actuator: force reference = nominal load minus c_sky times body velocity minus the ride-height levelling (k_level times the low-pass filtered suspension travel plus its bounded integral), bounded to the actuator's force range at alpha = 0."""

    ORDER = 80
    INPUTS = (("v_s", 0.0, None), ("travel", 0.0, None))
    OUTPUTS = (("F_ref", ("v_s", "travel")),)
    PARAMETERS = ("c_sky", "gamma_max") + _GEOMETRY + _LEVEL
    DEFAULT_STEP = 1e-3

    def make_model(self):
        return SkyhookLaw(Geometry(**self.params(*_GEOMETRY)), self.gamma_max, self.c_sky,
                          **self.params(*_LEVEL))

    def compute_outputs(self):
        self.F_ref = self.model.F_ref(self.v_s, self.travel)

    def advance(self, h):
        self.model.advance(self.v_s, self.travel, h)
