"""FMU script: VgaCurrentController (current PI with anti-windup and R feed-forward)."""

from ...control import CurrentController
from ..slave import VgaSlave
from ...parameters import CurrentControl, group_fields

_P = group_fields(CurrentControl)
_ALL = ("M_ref", "I")


class VgaCurrentController(VgaSlave):
    """VGA current controller: PI with anti-windup, resistance feed-forward and current/voltage limits, eqs. (26)-(29)."""

    ORDER = 30
    INPUTS = (("M_ref", 0.0, None), ("I", 0.0, None))
    OUTPUTS = (("U", _ALL), ("I_ref", ("M_ref",)))
    PARAMETERS = _P

    def make_model(self):
        return CurrentController(CurrentControl(**self.params(*_P)))

    def compute_outputs(self):
        self.U, self.I_ref = self.model.output(self.M_ref, self.I)

    def advance(self, h):
        self.model.step(self.M_ref, self.I, h)
