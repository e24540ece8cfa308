"""FMU script: VgaActuator (the whole controlled actuator, for a vehicle model).

The cascade of the five component FMUs (kinematics, drive, force, angle and
current controllers) as one :class:`vga_fmu.actuator.Actuator`. A communication
step H is split into equal control steps of at most ``dt_control`` (the drive
substeps at most ``dt_max`` inside each), and the inputs are continued linearly
from the last two communication points inside the step
(:mod:`vga_fmu.coupling`), so that a vehicle model can couple it at steps up to
1 ms, fixed or variable (docs/vehicle-integration.md).
"""

import math

from ...actuator import ENERGY_TERMS, Actuator
from ...coupling import Coupled
from ..slave import ReachWarning, VgaSlave
from ...parameters import (AngleControl, Bus, CurrentControl, ForceControl, Friction, Geometry,
                                Hold, Motor, default, group_fields)

_GEOMETRY = group_fields(Geometry)
_MOTOR = group_fields(Motor)
_FRICTION = group_fields(Friction)
_CURRENT = ("P_m", "I_m")
_ANGLE = group_fields(AngleControl)
_FORCE = group_fields(ForceControl)
_BUS = group_fields(Bus)
_HOLD = group_fields(Hold)
#: the energy audit's outputs (Actuator.energy_terms), docs/full-vehicle.md, "Energy audit"
_ENERGIES = ENERGY_TERMS
_ALL = ("F_ref", "alpha")
_F0 = default("m_l") * default("g")  # nominal load: the force at rest, gamma = 0


class VgaActuator(VgaSlave):
    """Variable geometry actuator, controlled: force reference and wishbone angle in, actuator force and electrical power out (kinematics, drive and the three controllers of eqs. (4)-(34))."""

    ORDER = 60
    INPUTS = (("F_ref", _F0, None), ("alpha", 0.0, (-math.pi / 4, math.pi / 4)))
    OUTPUTS = ((("F_act", ("alpha",)), ("P_elec", ()), ("E_elec", ()), ("E_bus", ()), ("gamma", ()), ("I", ()),
               ("U", _ALL), ("M_fric", ()), ("P_bus", ()), ("I_bus", ()), ("E_spring", ("alpha",)))
               + tuple((n, ()) for n in _ENERGIES if n != "E_bus")
               + (("F_min", ("alpha",)), ("F_max", ("alpha",)), ("saturated", _ALL)))
    DESCRIPTIONS = {"P_elec": "Electrical power taken by the motor, mean over the last communication step "
                              "(the increase of E_elec over it divided by its length; 0 before the first "
                              "step; instantaneous power: U*I)"}
    STEP_STATE = ("_P_mean", "_P_bus_mean")
    PARAMETERS = (_GEOMETRY + _MOTOR + _FRICTION + _CURRENT + _ANGLE + _FORCE
                  + ("gamma_start", "dt_control", "dt_max") + _BUS + _HOLD)
    BOOLEANS = (("friction", True, "LuGre friction on (true) or off (false)"),
                ("regenerative", True, "The drive returns negative bus power to the bus (true) or dissipates "
                                       "it (false), (B3)"),
                ("hold", True, "The hold (H1)-(H2): zero current while stiction holds the resting arm and "
                               "the force error is within F_hold (true, the default); the paper's cascade "
                               "always (false)"),
                ("start_at_equilibrium", True,
                 "Start at rest in the equilibrium that holds the start values of F_ref and alpha: arm "
                 "angle from F_act = F_ref, zero controller error, zero or least holding current (true); "
                 "or at gamma_start with the controllers at zero (false)"))
    FIXED = ("gamma_start", "start_at_equilibrium", "regenerative", "hold")
    DEFAULT_STEP = 1e-3
    CONTINUED_INPUTS = True
    H_VALIDATED = 1e-3  # docs/vehicle-integration.md, accuracy for long steps

    def make_model(self):
        motor = Motor(**self.params(*_MOTOR))
        hold = Hold(**self.params(*_HOLD))  # validated whether the hold is on or not
        act = Actuator(
            Geometry(**self.params(*_GEOMETRY)), motor,
            Friction(**self.params(*_FRICTION)) if self.friction else None,
            CurrentControl(**self.params(*_CURRENT), R=motor.R, K=motor.K, U_max=motor.U_max,
                           I_max=motor.I_max),
            AngleControl(**self.params(*_ANGLE)), ForceControl(**self.params(*_FORCE)),
            self.gamma_start, self.dt_control, self.dt_max, Bus(**self.params(*_BUS)), self.regenerative,
            hold if self.hold else None)
        return Coupled(act, 2)

    def initial_state(self):
        if not self.start_at_equilibrium:
            return []
        return self.model.model.set_equilibrium(self.F_ref, self.alpha)

    def compute_direct(self):
        act = self.model.model
        F_ref, alpha = self.model.inputs.at_end() if self._continued else (self.F_ref, self.alpha)  # inputs_now
        self.F_act, _, g_ref, _, self.U, _ = act.outputs(F_ref, alpha)  # as Actuator.evaluate
        why = act.saturation(F_ref, alpha, g_ref, self._why != 0)  # Actuator.reach(alpha) on the way
        self.F_min, self.F_max = act._F_min, act._F_max
        self.saturated = 1.0 if why else 0.0
        if why and not self._why:  # an episode starts; it lasts until the actuator can follow again
            self._cannot_follow(why, F_ref, alpha)
        self._why = why
        self.E_spring = act.spring_energy(alpha)

    def compute_outputs(self):
        self.compute_direct()
        act = self.model.model
        d = act.drive
        self.gamma, self.I, self.M_fric = d.gamma, d.I, d.M_fric
        self.P_elec = self._P_mean
        self.E_elec = act.E_elec
        self.P_bus = self._P_bus_mean
        self.I_bus = self._P_bus_mean / act.converter.p.U_bus
        self.__dict__.update(zip(_ENERGIES, act.energy_terms()))

    _why = 0  # Actuator.saturation at the last outputs: an episode of "cannot follow" while not 0
    _episodes = 0  # episodes warned of
    MAX_REACH_WARNINGS = 5  # episodes warned of per instance; saturated shows every one

    def _cannot_follow(self, why, F_ref, alpha):
        """Warn the host once per episode (up to MAX_REACH_WARNINGS): FMI log and Python warnings."""
        self._episodes += 1
        if self._episodes > self.MAX_REACH_WARNINGS:
            return
        F_min, F_max = self.F_min, self.F_max
        what = (f"F_ref = {F_ref:.1f} N is outside the force range the actuator can reach at alpha = "
                f"{alpha:.4g} rad, F_min = {F_min:.1f} N to F_max = {F_max:.1f} N" if why == 1 else
                f"the arm is at its end stop (gamma = {self.gamma:.4g} rad) with F_ref = {F_ref:.1f} N "
                f"(reachable at alpha = {alpha:.4g} rad: F_min = {F_min:.1f} N to F_max = {F_max:.1f} N)")
        last = ("; no further warnings from this instance (the output saturated shows every episode)"
                if self._episodes == self.MAX_REACH_WARNINGS else "")
        msg = (f"{self.instance_name}: at t = {self._t_end:.6g} s {what}: F_act = {self.F_act:.1f} N does "
               f"not follow F_ref (the total wishbone force; the static load m_l g is {self.m_l * self.g:g} N) until it is back in "
               f"range; saturated = 1 until then (docs/vehicle-integration.md, \"When the actuator cannot "
               f"follow\"){last}")
        self.warn_host(msg, ReachWarning)

    _P_mean = 0.0  # P_elec: mean over the last communication step [W]
    _P_bus_mean = 0.0  # P_bus likewise

    def advance(self, h):
        act = self.model.model
        E0, B0 = act.E_elec, act.converter.E_bus  # as reported at t (the start-up correction may revise them)
        self.model.step((self.F_ref, self.alpha), h)
        self._P_mean = (act.E_elec - E0) / h
        self._P_bus_mean = (act.converter.E_bus - B0) / h
