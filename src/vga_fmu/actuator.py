"""The whole actuator cascade in-process: kinematics, drive and three controllers.

The same library objects that the five FMUs wrap, stepped in the same
Gauss-Seidel order (kinematics -> force -> angle -> current -> drive): at each
control instant every output is evaluated at the current time from the current
states and inputs, then every state is advanced with those values held.

The hold (docs/full-vehicle.md, "The VGA's hold"), when switched on: a resting
arm whose spring moment the reductor's stiction can carry needs no current, so
while

    |F_ref - F_act| <= F_hold,  |dF_ref/dt| <= dF_ref_hold,
    |gamma_dot| <= gamma_dot_hold,  |M_d| <= i F_c                                 (H1)

the angle controller's output is replaced by M_ref = 0 and the integral parts
of the force and angle controllers are held (their filters run on)      (H2).
(F_c, the Coulomb level, is the friction a resting arm is sure of; F_s is
reached only at breakaway; dF_ref/dt is the input slope of :meth:`Actuator.advance`,
0 in :meth:`Actuator.control_step`.) Outside (H1) the cascade is the paper's.

Bus and energy audit: every control sample's terminal energy U I h goes through
the drive model (:mod:`vga_fmu.converter`, (B1)-(B4)) to the bus energy E_bus;
the drive integrates the copper and friction losses; the wheel work W_mech is
the integral of F_act d(l sin alpha) over the wishbone motion of
:meth:`Actuator.advance` (inputs linear over a step). Standard library only.
"""

from __future__ import annotations

import math

from .control import AngleController, CurrentController, ForceController, clamp, gamma_ff
from .converter import Converter
from .drive import Drive
from .kinematics import Kinematics, gamma_of_F

#: the arm is at its end stop when the force controller asks for the bound (34), |gamma_ref| = gamma_max,
#: and the arm is within this fraction of it, |gamma| >= END_STOP gamma_max (:meth:`Actuator.saturation`)
END_STOP = 0.99
from .parameters import (AngleControl, Bus, CurrentControl, ForceControl, Friction,
                         Geometry, Hold, Motor, check, default, substep_count)


#: the terms of :meth:`Actuator.energy_terms`, in its order (docs/full-vehicle.md, "Energy audit")
ENERGY_TERMS = ("E_bus", "E_drive", "E_dump", "E_cu", "E_fric", "E_kin", "E_mag", "W_mech", "t_bus_over")


class Actuator:
    """The controlled VGA: F_ref and alpha in, F_act and electrical power out.

    Parameters
    ----------
    geometry, motor, friction, current, angle, force :
        Parameter groups (defaults: the paper's Tables I-III); ``friction=None``
        switches friction off.
    gamma_start : float
        Initial arm angle [rad].
    dt_control : float
        Sample time of the controllers and kinematics [s].
    dt_max : float
        Largest internal substep of the drive [s].
    bus : Bus
        The drive between terminals and DC bus (:mod:`vga_fmu.converter`; default values).
    regenerative : bool
        Whether the drive returns negative bus power to the bus (B3).
    hold : Hold or None
        The hold (H1)-(H2) with its band; ``None`` (default) switches it off.
    """

    def __init__(self, geometry: Geometry | None = None, motor: Motor | None = None,
                 friction: Friction | None = Friction(), current: CurrentControl | None = None,
                 angle: AngleControl | None = None, force: ForceControl | None = None,
                 gamma_start: float = 0.0, dt_control: float = 1e-4,
                 dt_max: float = default("dt_max"), bus: Bus | None = None, regenerative: bool = True,
                 hold: Hold | None = None):
        self.geometry = geometry or Geometry()
        motor = motor or Motor()
        self.kinematics = Kinematics(self.geometry)
        self.drive = Drive(motor, friction, gamma_start, dt_max)
        self.current = CurrentController(current or CurrentControl(R=motor.R, K=motor.K,
                                                                   U_max=motor.U_max, I_max=motor.I_max))
        self.angle = AngleController(angle)
        self.force = ForceController(force, self.geometry)
        self.dt_control = check("dt_control", dt_control)
        self.E_elec = 0.0
        self.converter = Converter(bus, regenerative)
        self.W_mech = 0.0  # work done on the suspension, integral of F_act d(l sin alpha) [J]
        self._l = self.geometry.l
        self._dalpha = 0.0  # d(alpha)/dt over the current advance() [rad/s]
        # l sin(alpha) where the last step ended, and whether there was one: a host's next input may
        # start elsewhere (inputs continued linearly over a step jump at the next communication
        # point), and W_mech counts that jump too, so that it is the work along the path the spring saw
        self._s_end, self._s_set = 0.0, 0.0
        self._hold = hold is not None and friction is not None
        hp = hold if hold is not None else Hold()
        self._F_hold, self._gd_hold, self._dF_hold = hp.F_hold, hp.gamma_dot_hold, hp.dF_ref_hold
        self._dF = 0.0  # dF_ref/dt over the current advance() [N/s]
        self._M_hold = motor.i * friction.F_c if friction is not None else 0.0
        self._memo = None  # (F_ref, alpha, outputs) of the last outputs() call, until the state changes
        self._gamma_max = self.force.p.gamma_max
        self._reach_alpha, self._F_min, self._F_max = float("nan"), 0.0, 0.0  # reach() at the last alpha

    def set_equilibrium(self, F_ref: float, alpha: float) -> list[str]:
        """Put the actuator at rest in the equilibrium that holds F_ref at alpha (docs/model.md,
        "Start at equilibrium").

        The arm angle solves F_act(alpha, gamma) = F_ref, eq. (11)
        (:func:`~vga_fmu.kinematics.gamma_of_F`), with gamma_dot = 0. The arm
        is at rest, (16) with omega_m = 0, when K I - M_fric = -M_d / i; at
        rest the LuGre bristles (21)-(22) hold up to the stiction moment F_s
        (M_fric = s0 z, |z| <= beta(0) = F_s / s0), so the current is zero
        while |M_d| / i <= F_s and otherwise the least that holds M_d. The
        controllers then sit at zero error: the lead-lag filter states are 0,
        the force integral is gamma - gamma_ff(F_ref) (32)-(33), the angle
        integral K I (30), the current integral 0, so that U = R I (27) keeps
        I. E_elec starts at 0.

        Returns the warnings (empty when the equilibrium is exact): a force
        outside the arm's range (the nearer end of the range is taken) or an
        integral part or current beyond its bound (clamped; the controllers
        then start with an error).
        """
        g, d, warn = self.geometry, self.drive, []
        gamma, inside = gamma_of_F(F_ref, alpha, g, self.force.p.gamma_max)
        if not inside:
            warn.append(f"F_ref = {F_ref} N is outside the force range at alpha = {alpha} rad; the arm "
                        f"starts at the end of its range, gamma = {gamma} rad")
        _, Md = self.kinematics.forces(alpha, gamma)
        m = d.motor
        hold = -Md / m.i  # = K I - M_fric at rest [N.m, motor shaft]
        cap = d.friction.F_s if d.friction is not None else 0.0
        M_rel = hold - cap if hold > cap else hold + cap if hold < -cap else 0.0
        I = clamp(M_rel / m.K, -self.current.p.I_max, self.current.p.I_max)
        if I != M_rel / m.K:
            warn.append(f"holding M_d = {Md} N.m needs I = {M_rel / m.K} A, beyond I_max; I = {I} A")
        d.set_state([I, gamma, 0.0, (m.K * I - hold) / d.friction.s0 if d.friction is not None else 0.0])
        a, f = self.angle, self.force
        a.x, a.x_i = 0.0, clamp(m.K * I, -a.I_max, a.I_max)
        f.x, f.x_i = 0.0, clamp(gamma - gamma_ff(F_ref, g), -f.I_max, f.I_max)
        if a.x_i != m.K * I or f.x_i != gamma - gamma_ff(F_ref, g):
            warn.append("an integral part of the angle or force controller is at its bound: the "
                        "controllers start with an error")
        self.current.x_i = 0.0
        self.E_elec = 0.0
        self.converter.set_state([0.0, 0.0, 0.0, 0.0])
        d.E_cu = d.E_fric = self.W_mech = 0.0
        self._s_end, self._s_set = g.l * math.sin(alpha), 1.0
        self._memo = None
        return warn

    def reach(self, alpha: float) -> tuple[float, float]:
        """(F_min, F_max) [N]: the forces the actuator can reach at the wishbone angle alpha [rad].

        The working range of Fig. 7 at this alpha, F_act (11) at gamma = -+gamma_max
        (:func:`vga_fmu.kinematics.force_range`); computed again only when alpha changes.
        """
        if alpha != self._reach_alpha:
            self._F_min, self._F_max = self.kinematics.force_range(alpha, self._gamma_max)
            self._reach_alpha = alpha
        return self._F_min, self._F_max

    def saturation(self, F_ref: float, alpha: float, gamma_ref: float, ongoing: bool = False) -> int:
        """Whether the actuator can follow F_ref now: 0 it can; 1 F_ref is outside :meth:`reach` at
        alpha; 2 the arm is at its end stop with F_ref inside the range: the reference gamma_ref of
        (32)-(34) at its bound +-gamma_max and |gamma| >= END_STOP gamma_max, or, while an episode of
        "cannot follow" is ``ongoing``, gamma_ref still at its bound (so that an episode ends only
        when the controller no longer asks for the stop, not as the arm wavers near END_STOP)."""
        F_min, F_max = self.reach(alpha)
        if F_ref < F_min or F_ref > F_max:
            return 1
        gm = self._gamma_max
        if abs(gamma_ref) >= gm and (ongoing or abs(self.drive.gamma) >= END_STOP * gm):
            return 2
        return 0

    def holds(self, F_ref: float, F: float, Md: float) -> bool:
        """Whether the hold (H1) applies now, with F_act = F and M_d = Md (False when it is off)."""
        return (self._hold and abs(F_ref - F) <= self._F_hold and abs(self._dF) <= self._dF_hold
                and abs(self.drive.gamma_dot) <= self._gd_hold and abs(Md) <= self._M_hold)

    def _outputs(self, F_ref: float, alpha: float) -> tuple:
        """(F_act, M_d, gamma_ref, M_ref, U, I_ref) now, in the Gauss-Seidel order."""
        d = self.drive
        F, Md = self.kinematics.forces(alpha, d.gamma)
        g_ref = self.force.output(F_ref, F)
        M_ref = 0.0 if self.holds(F_ref, F, Md) else self.angle.output(g_ref, d.gamma)  # (H2)
        U, I_ref = self.current.output(M_ref, d.I)
        return F, Md, g_ref, M_ref, U, I_ref

    def outputs(self, F_ref: float, alpha: float) -> tuple:
        """(F_act, M_d, gamma_ref, M_ref, U, I_ref) now: the tuple form of :meth:`evaluate`.

        No state change. The result is kept until the state changes (through
        this object's methods), so that the first control step of
        :meth:`advance` from the same instant and inputs reuses it.
        """
        y = self._outputs(F_ref, alpha)
        self._memo = (F_ref, alpha, y)
        return y

    def _signals(self, F_ref: float, alpha: float, y: tuple) -> dict:
        d = self.drive
        F, Md, g_ref, M_ref, U, I_ref = y
        return {"F_ref": F_ref, "alpha": alpha, "F_act": F, "M_d": Md, "gamma_ref": g_ref,
                "M_ref": M_ref, "U": U, "I_ref": I_ref, "gamma": d.gamma, "I": d.I,
                "P_elec": U * d.I, "M_fric": d.M_fric, "P_bus": self.converter.bus_power(U * d.I, d.I),
                "hold": self.holds(F_ref, F, Md)}

    def energies(self, alpha: float) -> dict:
        """The energy audit's terms now [J] (docs/full-vehicle.md, "Energy audit"): integrals since the
        start (bus, drive loss, dumped regeneration, copper, friction, wheel work) and the stored
        energies (kinetic J_r gamma_dot^2 / 2, magnetic L I^2 / 2, the spring's V of (3) at alpha)."""
        E_bus, E_drive, E_dump, E_cu, E_fric, E_kin, E_mag, W_mech, t_over = self.energy_terms()
        return {"E_bus": E_bus, "E_drive": E_drive, "E_dump": E_dump, "E_cu": E_cu, "E_fric": E_fric,
                "W_mech": W_mech, "E_kin": E_kin, "E_mag": E_mag, "E_spring": self.spring_energy(alpha),
                "E_elec": self.E_elec, "t_bus_over": t_over}

    def energy_terms(self) -> tuple:
        """The terms of :meth:`energies` that do not depend on alpha, in the order of :data:`ENERGY_TERMS`
        (a tuple: what an FMU's outputs take per step)."""
        d, c, m = self.drive, self.converter, self.drive.motor
        return (c.E_bus, c.E_loss, c.E_dump, d.E_cu, d.E_fric, 0.5 * m.J_r * d.gamma_dot * d.gamma_dot,
                0.5 * m.L * d.I * d.I, self.W_mech, c.t_over)

    def spring_energy(self, alpha: float) -> float:
        """The spring's stored energy V of (3) [J] at the wishbone angle alpha and the present gamma."""
        return self.kinematics.potential(alpha, self.drive.gamma)  # potential_energy, typed

    def _advance_states(self, F_ref: float, alpha: float, y, h: float) -> None:
        """Advance every state over h with the signals y of :meth:`_outputs` held."""
        F, Md, g_ref, M_ref, U, _ = y
        d = self.drive
        I0 = d.I
        self._memo = None
        if M_ref == 0.0 and self.holds(F_ref, F, Md):  # (H2): the integral parts held
            self.force._step_frozen(F_ref - F, h)
            self.angle._step_frozen(g_ref - d.gamma, h)
        else:
            self.force.step(F_ref, F, h)
            self.angle.step(g_ref, d.gamma, h)
        self.current.step(M_ref, I0, h)
        d.step(U, Md, h)
        # trapezoidal integral of U * I over the step (U is held, I varies)
        E = U * 0.5 * (I0 + d.I) * h
        self.E_elec += E
        self.converter.sample(E, I0, d.I, h)
        self.W_mech += F * self._l * math.cos(alpha) * self._dalpha * h

    def evaluate(self, F_ref: float, alpha: float) -> dict:
        """All signals at the current instant, in the Gauss-Seidel order (no state change)."""
        return self._signals(F_ref, alpha, self._outputs(F_ref, alpha))

    def control_step(self, F_ref: float, alpha: float, h: float) -> dict:
        """One sample of the cascade: evaluate all signals at t, then advance every state to t + h.

        Returns the signals at t (see :meth:`evaluate`).
        """
        y = self._outputs(F_ref, alpha)
        signals = self._signals(F_ref, alpha, y)
        self._dalpha = self._dF = 0.0
        self._wheel_jump(y[0], alpha)
        self._advance_states(F_ref, alpha, y, h)
        self._s_end = self._l * math.sin(alpha)
        return signals

    def _wheel_jump(self, F: float, alpha: float) -> None:
        """W_mech of the jump from where the last step ended to alpha (F at the new alpha)."""
        s = self._l * math.sin(alpha)
        if self._s_set != 0.0:
            self.W_mech += F * (s - self._s_end)
        self._s_set = 1.0

    def advance(self, F_ref: float, alpha: float, h: float, dF_ref: float = 0.0,
                dalpha: float = 0.0) -> None:
        """Advance over h [s] in equal control steps of at most dt_control.

        The inputs may change linearly over h: each control step starting at
        t + s samples F_ref + dF_ref s [N] and alpha + dalpha s [rad] (dF_ref in
        N/s, dalpha in rad/s; zero for inputs held over h).
        """
        n = substep_count(h, self.dt_control, "dt_control")  # ValueError beyond MAX_SUBSTEPS
        hs = h / n
        m = self._memo
        self._dalpha, self._dF = dalpha, dF_ref  # (the hold's decision may change with dF_ref: no memo then)
        y = (m[2] if m is not None and not self._hold and m[0] == F_ref and m[1] == alpha
             else self._outputs(F_ref, alpha))
        self._wheel_jump(y[0], alpha)
        self._advance_states(F_ref, alpha, y, hs)
        for j in range(1, n):
            s = j * hs
            F_ref_s = F_ref + dF_ref * s
            alpha_s = alpha + dalpha * s
            self._advance_states(F_ref_s, alpha_s, self._outputs(F_ref_s, alpha_s), hs)
        self._s_end = self._l * math.sin(alpha + dalpha * h)

    def get_state(self) -> list[float]:
        d = self.drive
        s = d.get_state()  # extended in place: one list, not one per term
        s += self.current.get_state()
        s += self.angle.get_state()
        s += self.force.get_state()
        s.append(self.E_elec)
        s += self.converter.get_state()
        s += [d.E_cu, d.E_fric, self.W_mech, self._s_end, self._s_set, self._dF]
        return s

    def set_state(self, s) -> None:
        s = [float(v) for v in s]
        self._memo = None
        self.drive.set_state(s[0:4])
        self.current.set_state(s[4:5])
        self.angle.set_state(s[5:7])
        self.force.set_state(s[7:9])
        self.E_elec = s[9]
        self.converter.set_state(s[10:14])
        self.drive.E_cu, self.drive.E_fric, self.W_mech = s[14], s[15], s[16]
        self._s_end, self._s_set, self._dF = s[17], s[18], s[19]


def simulate(F_ref, alpha, t_stop: float, h: float = 1e-4, **kwargs) -> dict:
    """Simulate the in-process cascade at sample time h; ``F_ref(t)``, ``alpha(t)`` are callables.

    Returns a dict of lists, one entry per sample t = 0, h, ..., t_stop - h,
    with the keys of :meth:`Actuator.evaluate` plus ``time`` and ``E_elec``
    (the electrical energy taken from 0 to t [J]).
    """
    act = Actuator(dt_control=h, **kwargs)
    out: dict[str, list] = {}
    for k in range(int(round(t_stop / h))):
        t = k * h
        out.setdefault("E_elec", []).append(act.E_elec)
        y = act.control_step(F_ref(t), alpha(t), h)
        out.setdefault("time", []).append(t)
        for key, val in y.items():
            out.setdefault(key, []).append(val)
    return out
