"""FMU script: EmActuator (direct-drive tubular permanent-magnet actuator with a passive spring: the baseline).

Physics in :mod:`vga_fmu.vehicle.em_actuator`, (M1)-(M6). The vehicle-facing
contract of VgaActuator where it applies: F_ref in, F_act, P_elec (mean over the
last communication step), E_elec, I, U out; the suspension travel rate in
instead of alpha (the back EMF). Inputs continued linearly between
communication points (:mod:`vga_fmu.coupling`).
"""

from ...coupling import Coupled
from ..slave import VgaSlave
from ...parameters import Bus, default, group_fields
from ...vehicle.em_actuator import EmActuator as EmActuatorModel
from ...vehicle.em_actuator import EmActuatorParameters

_P = group_fields(EmActuatorParameters)
_BUS = group_fields(Bus)
#: the energy audit's outputs (EmActuator.energies), docs/full-vehicle.md, "Energy audit"
_ENERGIES = ("E_bus", "E_drive", "E_dump", "E_cu", "E_mag", "W_mech", "t_bus_over")
_F0 = default("m_l") * default("g")


class EmActuator(VgaSlave):
    """Direct-drive electromagnetic suspension actuator (tubular permanent-magnet motor with a parallel spring carrying the static load, current-controlled): force reference and suspension travel rate in, actuator force, current, voltage and electrical power (regeneration credited) out."""

    ORDER = 120
    INPUTS = (("F_ref", _F0, (-1e5, 1e5)), ("travel_rate", 0.0, (-50.0, 50.0)))
    OUTPUTS = ((("F_act", ()), ("P_elec", ()), ("E_elec", ()), ("I", ()), ("U", ("F_ref", "travel_rate")),
                ("P_bus", ()), ("I_bus", ())) + tuple((n, ()) for n in _ENERGIES))
    DESCRIPTIONS = {
        "F_act": "Actuator force at the wheel: spring preload m_l g plus K_em I, (M5)",
        "P_elec": "Electrical power U*I, mean over the last communication step (the increase of E_elec over "
                  "it divided by its length; negative: regenerated; 0 before the first step)",
        "E_elec": "Electrical energy, integral of U*I (regeneration credited), (M6)",
        "I": "Winding current, (M4)",
        "U": "Winding voltage of the current loop now, (M2)",
    }
    STEP_STATE = ("_P_mean", "_P_bus_mean")
    PARAMETERS = _P + ("dt_em",) + _BUS
    BOOLEANS = (("start_at_equilibrium", True,
                 "Start holding the start value of F_ref at rest: I = (F_ref - m_l g)/K_em, the loop's integral "
                 "at R_em I (true); or at I = 0, holding m_l g (false)"),
                ("regenerative", True, "The drive returns negative bus power to the bus (true) or dissipates "
                                       "it (false), (B3)"))
    FIXED = ("start_at_equilibrium", "regenerative")
    DEFAULT_STEP = 1e-3
    CONTINUED_INPUTS = True

    _P_mean = 0.0
    _P_bus_mean = 0.0

    def make_model(self):
        return Coupled(EmActuatorModel(EmActuatorParameters(**self.params(*_P)), self.dt_em,
                                       Bus(**self.params(*_BUS)), self.regenerative), 2)

    def initial_state(self):
        if self.start_at_equilibrium:
            self.model.model.set_equilibrium(self.F_ref, self.travel_rate)
        return []

    def compute_outputs(self):
        m = self.model.model
        F_ref, v = self.inputs_now()
        self.F_act, self.I, self.E_elec = m.F_act(), m.I, m.E_elec
        self.U = m.control(F_ref, v)[0]
        self.P_elec = self._P_mean
        self.P_bus = self._P_bus_mean
        self.I_bus = self._P_bus_mean / m.converter.p.U_bus
        e = m.energies()
        for n in _ENERGIES:
            setattr(self, n, e[n])

    def advance(self, h):
        m = self.model.model
        E0, B0 = m.E_elec, m.converter.E_bus
        self.model.step((self.F_ref, self.travel_rate), h)
        self._P_mean = (m.E_elec - E0) / h
        self._P_bus_mean = (m.converter.E_bus - B0) / h
