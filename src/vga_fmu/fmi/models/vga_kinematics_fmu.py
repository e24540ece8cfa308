"""FMU script: VgaKinematics (steady-state kinematics, eqs. (4)-(12))."""

import math

from ..slave import VgaSlave
from ...kinematics import Kinematics
from ...parameters import Geometry, group_fields

_GEOMETRY = group_fields(Geometry)
_ALL = ("alpha", "gamma")


class VgaKinematics(VgaSlave):
    """VGA kinematics: actuator force, disturbance moment and spring state from alpha and gamma, eqs. (4)-(12)."""

    ORDER = 10
    INPUTS = (("alpha", 0.0, (-math.pi / 4, math.pi / 4)), ("gamma", 0.0, None))
    OUTPUTS = (("F_act", _ALL), ("M_d", _ALL), ("l_s", _ALL), ("F_spring", _ALL), ("c_eff", _ALL))
    PARAMETERS = _GEOMETRY

    def make_model(self):
        return Kinematics(Geometry(**self.params(*_GEOMETRY)))

    def compute_outputs(self):
        self.F_act, self.M_d, self.l_s, self.F_spring, self.c_eff = self.model.evaluate(self.alpha, self.gamma)

    def advance(self, h):
        pass  # algebraic: no state
