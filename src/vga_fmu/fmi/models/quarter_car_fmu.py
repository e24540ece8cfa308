"""FMU script: QuarterCar (body, wheel, passive suspension, tyre; the VGA mounted through its wishbone).

Physics in :mod:`vga_fmu.vehicle`, eqs. (V1)-(V4); the inputs are continued
linearly between communication points (:mod:`vga_fmu.coupling`) and integrated
with the implicit trapezoidal rule in substeps of at most dt_vehicle.
"""

from ...coupling import Coupled
from ..slave import VgaSlave
from ...parameters import default
from ...vehicle import QuarterCar as QuarterCarModel
from ...vehicle import QuarterCarParameters

_P = ("m_s", "m_u", "k_s", "c_s", "k_t", "c_t", "l", "m_l", "g", "MR")
_F0 = default("m_l") * default("g")
_OUTS = ("alpha", "a_s", "v_s", "z_s", "z_u", "travel", "tyre_deflection", "F_tyre_dyn")


class QuarterCar(VgaSlave):
    """Quarter car with the variable geometry actuator as suspension actuator: road height and actuator force in, wishbone angle, body motion, suspension travel and tyre load out."""

    ORDER = 70
    INPUTS = (("F_act", _F0, None), ("z_r", 0.0, None))
    OUTPUTS = (("alpha", ()), ("a_s", ("F_act",)), ("v_s", ()), ("z_s", ()), ("z_u", ()), ("travel", ()),
               ("tyre_deflection", ("z_r",)), ("F_tyre_dyn", ("z_r",)))
    PARAMETERS = _P + ("dt_vehicle",)
    DEFAULT_STEP = 1e-3
    CONTINUED_INPUTS = True

    def make_model(self):
        return Coupled(QuarterCarModel(QuarterCarParameters(**self.params(*_P)), self.dt_vehicle), 2)

    def compute_outputs(self):
        u = self.inputs_now()
        y = self.model.model.evaluate(u[0], u[1], self.model.inputs.slopes(u)[1])
        for name in _OUTS:
            setattr(self, name, y[name])

    def advance(self, h):
        self.model.step((self.F_act, self.z_r), h)
