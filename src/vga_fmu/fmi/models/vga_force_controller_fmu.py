"""FMU script: VgaForceController (feed-forward, lead-lag feedback, bound)."""

from ...control import ForceController
from ..slave import VgaSlave
from ...parameters import ForceControl, Geometry, default, group_fields

_P = group_fields(ForceControl)
_GEOMETRY = ("m_l", "g", "h0", "l", "l_a", "l_b")  # what (32) needs, through l_s0 (5) and F_s0 (15)
_ALL = ("F_ref", "F_act")
_F0 = default("m_l") * default("g")  # nominal load: the force at rest, gamma = 0


class VgaForceController(VgaSlave):
    """VGA force controller: feed-forward (32), lead-lag feedback with integral action (33) and bound (34)."""

    ORDER = 50
    INPUTS = (("F_ref", _F0, None), ("F_act", _F0, None))
    OUTPUTS = (("gamma_ref", _ALL),)
    PARAMETERS = _P + _GEOMETRY

    def make_model(self):
        return ForceController(ForceControl(**self.params(*_P)), Geometry(**self.params(*_GEOMETRY)))

    def compute_outputs(self):
        self.gamma_ref = self.model.output(self.F_ref, self.F_act)

    def advance(self, h):
        self.model.step(self.F_ref, self.F_act, h)
