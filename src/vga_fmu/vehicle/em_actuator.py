"""The direct-drive electromagnetic baseline: a tubular permanent-magnet actuator (TPMA) with a
passive spring carrying the static load (docs/full-vehicle.md, "The electromagnetic
baseline").

After Gysen, Paulides, Janssen and Lomonova, "Active electromagnetic suspension
system for improved vehicle dynamics", IEEE Trans. Veh. Technol. 59(3), 2010: a
linear actuator in parallel with a coil spring, mounted like the VGA (at the
wheel, motion ratio 1). The spring's preload carries the static corner load
F_static = m_l g (its stiffness belongs to the corner's k_s); the actuator adds
F_em = K_em I. The values are documented estimates (vga_fmu.parameters).

    I_ref = (F_ref - F_static) / K_em, bounded to +-I_max_em                    (M1)
    U = P_em (I_ref - I) + xi + K_em v, bounded to +-U_lim                        (M2)
    U_lim = min(U_max_em, U_bus - (2 R_on + R_series) |I|)                        (M2a)
    xi' = I_em (I_ref - I), frozen while U saturates in its direction             (M3)
    L_em I' = U - R_em I - K_em v                                                 (M4)
    F_act = F_static + K_em I                                                     (M5)
    P_elec = U I,  E_elec' = U I                                                  (M6)

v is the suspension travel rate (extension positive; F_act > 0 pushes body and
wheel apart, so the mechanical power given to the suspension is K_em I v and
the back EMF is K_em v). The current loop (M1)-(M3) is a PI with back-EMF
feed-forward whose zero cancels the winding pole R_em / L_em (P_em = L_em
omega_c, I_em = R_em omega_c: a closed-loop current bandwidth omega_c), sampled
every dt_em with the voltage held between samples (a PWM amplifier's mean).
(M2a): the amplifier is the drive's H-bridge on the bus (no boost stage), so at
full duty it gives the bus voltage less the drop over its conducting switches
and the series resistance, (B5) of :mod:`vga_fmu.converter`, evaluated at the
sample's start; U_max_em is the winding's and amplifier's own rating (it binds
only on a bus above it). Where the current loop needs more, the voltage
saturates: the force is not held (the winding's R_em I plus the back EMF K_em v
above U_lim).
(M4) is integrated exactly over each sample for v linear in time. Power
balance: U I = R_em I^2 + K_em v I + d(L_em I^2 / 2)/dt; with regeneration
credited, P_elec < 0 is energy returned to the supply at 100 % efficiency
(an upper bound on what the baseline can recover). Holding a force costs the
copper loss R_em (F_ref - F_static)^2 / K_em^2 whatever the motion: the point
of the comparison with the VGA (docs/full-vehicle.md).

Bus and energy audit (docs/full-vehicle.md, "Bus power", "Energy audit"): each
sample's terminal energy goes through the drive model
(:mod:`vga_fmu.converter`, (B1)-(B4)) to the bus energy E_bus; the copper loss
R_em times the integral of I^2 and the mechanical work K_em I v given to the
suspension (negative: taken from it) are integrated by the trapezoidal rule
over each sample, so that E_elec = E_cu + W_mech + the change of L_em I^2 / 2
and E_bus = E_elec + E_drive + E_dump (the energy a non-regenerative drive
dissipates is taken from the bus instead of returned). Standard library only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..converter import Converter
from ..parameters import Bus, check, default
from ..parameters import ParameterGroup as _Group


@dataclass(frozen=True)
class EmActuatorParameters(_Group):
    """Force constant, winding, limits and current loop of the TPMA; m_l g is its spring's preload."""

    K_em: float = default("K_em")
    R_em: float = default("R_em")
    L_em: float = default("L_em")
    I_max_em: float = default("I_max_em")
    U_max_em: float = default("U_max_em")
    P_em: float = default("P_em")
    I_em: float = default("I_em")
    m_l: float = default("m_l")
    g: float = default("g")

    @property
    def F_static(self) -> float:
        """Preload of the parallel spring: the static corner load m_l g [N]."""
        return self.m_l * self.g


class EmActuator:
    """The TPMA of (M1)-(M6) with its current loop sampled every ``dt_em``.

    State: current I [A], the PI integral xi [V], the electrical energy E_elec [J]
    and the voltage of the last sample U [V]. Starts at rest holding F_static
    (I = 0). ``advance(F_ref, v, h, dF_ref, dv)``: inputs linear over the step
    (the protocol of :class:`vga_fmu.coupling.Coupled`). ``bus``, ``regenerative``: the drive
    between terminals and DC bus (:class:`vga_fmu.converter.Converter`); its state, the copper
    loss E_cu and the mechanical work W_mech follow in the state.
    """

    def __init__(self, p: EmActuatorParameters | None = None, dt_em: float = default("dt_em"),
                 bus: Bus | None = None, regenerative: bool = True):
        self.p = p if p is not None else EmActuatorParameters()
        self.dt_em = check("dt_em", dt_em)
        self.I = self.xi = self.E_elec = self.U = 0.0
        self.converter = Converter(bus, regenerative)
        self.E_cu = self.W_mech = 0.0

    def get_state(self) -> list[float]:
        return [self.I, self.xi, self.E_elec, self.U] + self.converter.get_state() + [self.E_cu, self.W_mech]

    def set_state(self, s) -> None:
        s = [float(v) for v in s]
        self.I, self.xi, self.E_elec, self.U = s[0:4]
        self.converter.set_state(s[4:8])
        self.E_cu, self.W_mech = s[8], s[9]

    def energies(self) -> dict:
        """The energy audit's terms now [J]: integrals since the start and the magnetic L_em I^2 / 2."""
        c = self.converter
        return {"E_bus": c.E_bus, "E_drive": c.E_loss, "E_dump": c.E_dump, "E_cu": self.E_cu,
                "W_mech": self.W_mech, "E_mag": 0.5 * self.p.L_em * self.I * self.I, "E_elec": self.E_elec,
                "t_bus_over": c.t_over}

    def set_equilibrium(self, F_ref: float, v: float = 0.0) -> None:
        """At rest holding F_ref: I = I_ref of (M1), xi = the voltage that holds it, (M4) at I' = 0."""
        p = self.p
        I = self._I_ref(F_ref)
        self.I = I
        self.xi = p.R_em * I
        self.U = self.control(F_ref, v)[0]

    def _I_ref(self, F_ref: float) -> float:
        p = self.p
        I = (F_ref - p.F_static) / p.K_em
        return -p.I_max_em if I < -p.I_max_em else p.I_max_em if I > p.I_max_em else I

    def U_lim(self) -> float:
        """The voltage limit (M2a) at the present current [V]: the amplifier's rating or the bus."""
        U = self.converter.U_limit(self.I)
        return 0.0 if U < 0.0 else U if U < self.p.U_max_em else self.p.U_max_em

    def control(self, F_ref: float, v: float) -> tuple[float, float]:
        """(U, e): the voltage (M2) now and the current error."""
        p = self.p
        e = self._I_ref(F_ref) - self.I
        U = p.P_em * e + self.xi + p.K_em * v
        Um = self.U_lim()
        return (-Um if U < -Um else Um if U > Um else U), e

    def F_act(self) -> float:
        """(M5) [N]."""
        return self.p.F_static + self.p.K_em * self.I

    def _electrical(self, U: float, v0: float, dv: float, h: float) -> tuple[float, float]:
        """(I(h), integral of I over h) of (M4) for U held and v = v0 + dv s, exact."""
        p = self.p
        R, L, K = p.R_em, p.L_em, p.K_em
        tau = L / R
        a = math.exp(-h / tau)
        Ip0 = (U - K * v0) / R + K * dv * L / (R * R)  # particular solution at s = 0
        c = self.I - Ip0
        I_h = Ip0 - K * dv * h / R + c * a
        area = Ip0 * h - K * dv * h * h / (2 * R) + c * tau * (1.0 - a)
        return I_h, area

    def advance(self, F_ref: float, v: float, h: float, dF_ref: float = 0.0, dv: float = 0.0) -> None:
        """Advance over h [s] with F_ref + dF_ref s and v + dv s, in samples of at most dt_em."""
        p = self.p
        n = max(1, math.ceil(h / self.dt_em - 1e-9))
        hs = h / n
        for j in range(n):
            s0 = j * hs
            F, vv = F_ref + dF_ref * s0, v + dv * s0
            U, e = self.control(F, vv)
            unsat = p.P_em * e + self.xi + p.K_em * vv
            Um = self.U_lim()
            if not ((unsat > Um and e > 0.0) or (unsat < -Um and e < 0.0)):
                self.xi += p.I_em * e * hs  # (M3), conditional integration
            I_h, area = self._electrical(U, vv, dv, hs)
            E = U * area
            self.E_elec += E  # (M6): U held over the sample
            I0 = self.I
            self.converter.sample(E, I0, I_h, hs)
            self.E_cu += p.R_em * 0.5 * (I0 * I0 + I_h * I_h) * hs
            self.W_mech += p.K_em * 0.5 * (I0 * vv + I_h * (vv + dv * hs)) * hs
            self.I, self.U = I_h, U
