"""FMU script: VgaAngleController (lead-lag with integral action and anti-windup)."""

from ...control import AngleController
from ..slave import VgaSlave
from ...parameters import AngleControl, group_fields

_P = group_fields(AngleControl)
_ALL = ("gamma_ref", "gamma")


class VgaAngleController(VgaSlave):
    """VGA angle controller: lead-lag with integral action and anti-windup giving the motor-shaft moment reference, eq. (30)."""

    ORDER = 40
    INPUTS = (("gamma_ref", 0.0, None), ("gamma", 0.0, None))
    OUTPUTS = (("M_ref", _ALL),)
    PARAMETERS = _P

    def make_model(self):
        return AngleController(AngleControl(**self.params(*_P)))

    def compute_outputs(self):
        self.M_ref = self.model.output(self.gamma_ref, self.gamma)

    def advance(self, h):
        self.model.step(self.gamma_ref, self.gamma, h)
