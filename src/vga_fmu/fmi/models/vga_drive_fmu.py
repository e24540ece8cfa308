"""FMU script: VgaDrive (DC motor + LuGre friction + reductor + arm inertia)."""

from ...drive import Drive
from ..slave import VgaSlave
from ...parameters import Friction, Motor, group_fields

_MOTOR = ("K", "R", "L", "i", "J_r")
_FRICTION = group_fields(Friction)


class VgaDrive(VgaSlave):
    """VGA drive: DC motor (17)-(20), LuGre friction (21)-(23), reductor (13) and arm inertia (16)."""

    ORDER = 20
    INPUTS = (("U", 0.0, None), ("M_d", 0.0, None), ("omega_imposed", 0.0, None))
    OUTPUTS = (("gamma", ()), ("gamma_dot", ()), ("omega_m", ()), ("I", ()), ("M_rel", ()),
               ("M_fric", ()), ("P_elec", ("U",)))
    PARAMETERS = _MOTOR + _FRICTION + ("gamma_start", "dt_max")
    BOOLEANS = (("friction", True, "LuGre friction on (true) or off (false)"),
                ("speed_imposed", False, "Test-bench mode (Fig. 6): the motor speed follows the input "
                 "omega_imposed instead of the equation of motion (16)"))
    FIXED = ("gamma_start",)

    def make_model(self):
        friction = Friction(**self.params(*_FRICTION)) if self.friction else None
        return Drive(Motor(**self.params(*_MOTOR)), friction, self.gamma_start, self.dt_max)

    def compute_outputs(self):
        d = self.model
        self.gamma, self.gamma_dot, self.omega_m = d.gamma, d.gamma_dot, d.omega_m
        self.I, self.M_rel, self.M_fric = d.I, d.M_rel, d.M_fric
        self.P_elec = self.U * d.I

    def advance(self, h):
        if self.speed_imposed:
            self.model.step_imposed_speed(self.U, self.omega_imposed, h)
        else:
            self.model.step(self.U, self.M_d, h)
