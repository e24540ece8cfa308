"""FMU script: FullCarController (suspension control of the whole car: four force references).

Law in :mod:`vga_fmu.vehicle.suspension`, (C1)-(C6): modal skyhook on the heave
velocity and the roll and pitch rates, levelling on the mean travel, attitude
control by the feed-forward of the load transfer from a_x and a_y and bounded
integrals on the roll and pitch travels; each reference bounded to the VGA's force
range at alpha = 0. With ``ride_model`` the law (C7): the LQR of
:mod:`vga_fmu.vehicle.ride_lqr`, designed at initialisation from the car's parameters and
the design inputs, on the travels, travel rates, the body's attitude and rates and the road heights
under the wheels (the seat acceleration from its own model of the body, (C8)), with the integrals and the feed-forward. The states (levelling filter,
three integrals, the model mode's actuator model and Wk filter) are advanced with the
inputs held over the communication step, as in Skyhook.
"""

from operator import attrgetter

from ..slave import VgaSlave
from ...parameters import Geometry, group_fields
from ...vehicle.full_car import CORNERS, FullCarParameters
from ...vehicle.suspension import RIDE_PARAMETERS, FullCarControl

_GEOMETRY = group_fields(Geometry)
_CAR = group_fields(FullCarParameters)
_LAW = ("c_sky", "k_level", "T_level", "ki_level", "F_level_max", "k_att", "ki_att", "F_att_max", "k_ff",
        "roll_split_f")
_TRAVELS = tuple(f"travel_{c}" for c in CORNERS)
_RATES = tuple(f"travel_rate_{c}" for c in CORNERS)
_ROAD = tuple(f"z_r_{c}" for c in CORNERS)
_F_REF = tuple(f"F_ref_{c}" for c in CORNERS)
_IN = ("v_z", "pitch_rate", "roll_rate") + _TRAVELS + ("a_x", "a_y") + _RATES + ("z", "pitch", "roll") + _ROAD
_inputs = attrgetter(*_IN)  # obj -> the tuple of its inputs, in _IN order (one C call)


class FullCarController(VgaSlave):
    """Suspension controller of the full car for four variable geometry actuators: modal skyhook damping of heave, pitch and roll, ride-height levelling, roll and pitch attitude control by the feed-forward of the load transfer from the longitudinal and lateral accelerations and slow integrals, or (ride_model) an LQR designed from the car's parameters on the Wk-weighted seat acceleration; four force references bounded to the actuator's range at alpha = 0."""

    ORDER = 110
    INPUTS = (tuple((n, 0.0, (-50.0, 50.0)) for n in ("v_z", "pitch_rate", "roll_rate"))
              + tuple((n, 0.0, (-1.0, 1.0)) for n in _TRAVELS)
              + (("a_x", 0.0, (-50.0, 50.0)), ("a_y", 0.0, (-50.0, 50.0)))
              + tuple((n, 0.0, (-50.0, 50.0)) for n in _RATES)
              + (("z", 0.0, (-2.0, 2.0)), ("pitch", 0.0, (-1.0, 1.0)), ("roll", 0.0, (-1.0, 1.0)))
              + tuple((n, 0.0, (-2.0, 2.0)) for n in _ROAD))
    OUTPUTS = tuple((f"F_ref_{c}", _IN) for c in CORNERS)
    PARAMETERS = _CAR + _LAW + RIDE_PARAMETERS + ("gamma_max",) + tuple(n for n in _GEOMETRY if n not in _CAR)
    BOOLEANS = (("ride_model", False, "The model-based law (C7): an LQR designed at initialisation from the "
                                      "car's parameters and the ride design inputs (true); the modal skyhook "
                                      "(C2)-(C6) (false)"),)
    FIXED = ("ride_model",) + RIDE_PARAMETERS
    DEFAULT_STEP = 1e-3

    def make_model(self):
        return FullCarControl(FullCarParameters(**self.params(*_CAR)),
                              Geometry(**self.params(*_GEOMETRY)), self.gamma_max, **self.params(*_LAW),
                              ride_model=self.ride_model, **self.params(*RIDE_PARAMETERS))

    def _args(self):
        """The law's arguments from the inputs: (v_z, pitch_rate, roll_rate, travels, a_x, a_y,
        travel_rates, body = (z, pitch, roll), road), from one read of all inputs."""
        v = _inputs(self)
        return v[0], v[1], v[2], v[3:7], v[7], v[8], v[9:13], v[13:16], v[16:20]

    def compute_outputs(self):
        self.__dict__.update(zip(_F_REF, self.model.F_ref(*self._args())))

    def advance(self, h):
        a = self._args()
        self.model.advance(*a[:6], h, *a[6:])
