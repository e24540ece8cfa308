"""FMU script: FullCar (7-DOF ride model: body heave, pitch, roll and four wheels; a VGA at each corner).

Physics in :mod:`vga_fmu.vehicle.full_car`, eqs. (F1)-(F11); the inputs are
continued linearly between communication points (:mod:`vga_fmu.coupling`) and
integrated with the implicit trapezoidal rule in substeps of at most
dt_vehicle, as QuarterCar.
"""

from ...coupling import Coupled
from ..slave import VgaSlave
from ...parameters import default, group_fields
from ...vehicle.full_car import CORNERS, DIRECT_OUTPUTS, N_INPUTS, STATE_OUTPUTS
from ...vehicle.full_car import FullCar as FullCarModel
from ...vehicle.full_car import FullCarParameters

_P = group_fields(FullCarParameters)
_F0 = default("m_l") * default("g")
_F = tuple(f"F_act_{c}" for c in CORNERS)
_Z = tuple(f"z_r_{c}" for c in CORNERS)
_ACC = _F + ("a_x", "a_y")  # what the body accelerations depend on directly
_CORNER_OUTS = ("alpha", "travel", "travel_rate", "F_tyre_dyn")
_OUTS = (("z", ()), ("v_z", ()), ("a_z", _ACC), ("a_seat", _ACC), ("roll", ()), ("roll_rate", ()),
         ("pitch", ()), ("pitch_rate", ()))
_OUTS += tuple((f"{k}_{c}", ()) for k in _CORNER_OUTS[:3] for c in CORNERS)
_OUTS += tuple((f"F_tyre_dyn_{c}", (f"z_r_{c}",)) for c in CORNERS)


class FullCar(VgaSlave):
    """Full car, 7 degrees of freedom (body heave, pitch, roll and four wheels) with a variable geometry actuator at each corner: four actuator forces, four road heights and the manoeuvre's longitudinal and lateral accelerations in; wishbone angles, heave acceleration at the centre of gravity and the driver's seat, roll and pitch, travels and dynamic tyre loads out."""

    ORDER = 100
    INPUTS = (tuple((n, _F0, (-1e5, 1e5)) for n in _F) + tuple((n, 0.0, (-2.0, 2.0)) for n in _Z)
              + (("a_x", 0.0, (-50.0, 50.0)), ("a_y", 0.0, (-50.0, 50.0))))
    OUTPUTS = _OUTS
    PARAMETERS = _P + ("dt_vehicle",)
    DEFAULT_STEP = 1e-3
    CONTINUED_INPUTS = True

    def make_model(self):
        return Coupled(FullCarModel(FullCarParameters(**self.params(*_P)), self.dt_vehicle), N_INPUTS)

    def compute_direct(self):
        u = self.inputs_now()
        dz = self.model.inputs.slopes(u)[4:8]
        self.__dict__.update(zip(DIRECT_OUTPUTS, self.model.model.direct_outputs(u[0:4], u[4:8], dz, u[8], u[9])))

    def compute_outputs(self):  # FullCarModel.evaluate, without building its dict
        self.compute_direct()
        self.__dict__.update(zip(STATE_OUTPUTS, self.model.model.state_outputs()))

    def advance(self, h):
        self.model.step(self._inputs_of(self), h)
