"""Skyhook suspension control with ride-height levelling for the VGA (issues 5, 8;
docs/vehicle-integration.md, section 5).

The actuator carries the static load, damps the body against an inertial
("sky") reference (Karnopp, Crosby, Harwood, "Vibration control using
semi-active force generators", J. Eng. Ind. 96(2), 1974, for the idea) and holds
the ride height:

    F_ref = F_nom - (c_sky v_s + k_level x_f + F_I) / MR,  bounded to [F_min, F_max]   (S1)
    F_I'  = ki_level x_f,  |F_I| <= F_level_max                                  (S2)
    T_level x_f' = x - x_f   (x_f = x when T_level = 0)                          (S3)

with F_nom = m_l g the force at the design position (gamma = 0, eq. (15)), MR
the actuator's motion ratio (the law's force is at the wheel, where the actuator
gives MR F_act; 1 by default), v_s
the body velocity (up positive), x the suspension travel (extension positive, 0
at the design position; vga_fmu.vehicle) and x_f the travel through a
first-order low pass. The bound is what the actuator can give at alpha = 0 by
(11): F_act(0, -gamma_max) <= F_act <= F_act(0, +gamma_max) (1.14 to 5.72 kN
for Table I, Fig. 4).

Why the levelling. The VGA's own force falls as the wishbone end rises (c_eff
of Fig. 4, a stiffness), but its force loop (32)-(34) returns F_act to F_ref
within about 0.5 s at any alpha: under control the actuator is a force source,
not a spring. Without a travel term, a body carried by the VGA alone (passive
spring k_s = 0) has no ride-height restoring force: the skyhook damping only
stops it moving (10 mm off stays 9.6 mm off). k_level x_f is that restoring
force, a spring in the controller; the slow integral F_I takes up a static
load other than m_l g (a payload; m_s g differing from m_l g), so that the
body comes back to the design position x = 0. The integral is bounded to
+-F_level_max and frozen while F_ref saturates in the direction it would
drive it further (conditional integration).

Why the filter (S3). Unfiltered (T_level = 0), k_level adds to the
suspension stiffness at every frequency: on the class C road the Wk-weighted
body acceleration of the default car (k_s = 20 kN/m) gets worse. Filtered,
the levelling stiffness is k_level / |1 + j omega T_level|: the full k_level
below the levelling band, 13 % of it at 5 Hz, where Wk weighs most.

Default gains (vga_fmu.parameters; the derivation is in docs/vehicle-integration.md,
section 5): for a body carried by the levelling alone (k_s = 0), with c = c_s +
c_sky and an ideal actuator, the slow pair of the body mode is
c T_level s^2 + c s + k_level = 0 (S4); critically damped, k_level = c / (4
T_level), a double pole at -1/(2 T_level), and an offset x0 decays as
x0 (1 + t / (2 T_level)) exp(-t / (2 T_level)): to 10 % after 7.8 T_level. With
T_level = 0.25 s that is 2 s (4 kN/m for c = 4 kN.s/m): a levelling band of
0.32 Hz, 3.6 times below the body mode. ki_level = k_level / (20 s).

With k_level = ki_level = 0 (and F_I = 0) (S1) is the plain skyhook law
F_nom - c_sky v_s, bit for bit.

State: x_f [m] and F_I [N]. :meth:`Skyhook.advance` integrates (S2)-(S3)
exactly for a travel linear in time over the step (held: the slope is 0).
F_ref is a direct feedthrough of v_s, and of x when T_level = 0 (with
T_level > 0, x acts through x_f). Standard library only (bundled in the
Skyhook FMU).
"""

from __future__ import annotations

import math

from ..kinematics import force_range
from ..parameters import Geometry, check, default


def F_range(g: Geometry, gamma_max: float) -> tuple[float, float]:
    """(F_min, F_max): the actuator force range at alpha = 0, eq. (11) at gamma = -+gamma_max [N]
    (:func:`vga_fmu.kinematics.force_range`)."""
    return force_range(0.0, g, gamma_max)


def _unbounded_F_ref(v_s: float, c_sky: float, F_nom: float, x_level: float, k_level: float, F_I: float,
                     r: float) -> float:
    """(S1) before the bound, r = 1 / MR (the wheel force c_sky v_s + k_level x_level + F_I over MR)."""
    return F_nom - c_sky * v_s * r - k_level * x_level * r - F_I * r


def skyhook_F_ref(v_s: float, c_sky: float, F_nom: float, F_min: float, F_max: float,
                  x_level: float = 0.0, k_level: float = 0.0, F_I: float = 0.0, MR: float = 1.0) -> float:
    """Skyhook force reference (S1) [N]: F_nom - (c_sky v_s + k_level x_level + F_I) / MR bounded to
    [F_min, F_max].

    x_level is the travel the levelling acts on (x_f of (S3), or x unfiltered) [m]; MR the actuator's
    motion ratio (1: the actuator at the wheel).
    """
    F = _unbounded_F_ref(v_s, c_sky, F_nom, x_level, k_level, F_I, 1.0 / MR)
    return F_min if F < F_min else F_max if F > F_max else F


class Skyhook:
    """The skyhook law with ride-height levelling, (S1)-(S3), for the actuator of geometry ``g``.

    Parameters
    ----------
    g : Geometry
        Table I (gives F_nom = m_l g and, with gamma_max, the force range).
    gamma_max : float
        Arm angle bound of (34) [rad].
    c_sky : float
        Skyhook damping coefficient [N.s/m].
    k_level : float
        Levelling stiffness on the filtered suspension travel [N/m] (0: none).
    T_level : float
        Time constant of the levelling filter (S3) [s] (0: the travel unfiltered).
    ki_level : float
        Levelling integral gain [N/(m.s)] (0: no integral).
    F_level_max : float
        Bound on the levelling integral F_I [N].

    State: the filtered travel x_f [m] and the integral F_I [N], both 0 at the start.
    """

    def __init__(self, g: Geometry | None = None, gamma_max: float = default("gamma_max"),
                 c_sky: float = default("c_sky"), k_level: float = default("k_level"),
                 T_level: float = default("T_level"), ki_level: float = default("ki_level"),
                 F_level_max: float = default("F_level_max"), MR: float = default("MR")):
        self.g = g if g is not None else Geometry()
        self.c_sky = check("c_sky", c_sky)
        self.k_level = check("k_level", k_level)
        self.T_level = check("T_level", T_level)
        self.ki_level = check("ki_level", ki_level)
        self.F_level_max = check("F_level_max", F_level_max)
        self.MR = check("MR", MR)
        self._r = 1.0 / self.MR
        self.F_nom = self.g.m_l * self.g.g
        self.F_min, self.F_max = F_range(self.g, check("gamma_max", gamma_max))
        self.x_f = 0.0
        self.F_I = 0.0
        self._h = self._a = None  # exp(-h / T_level) of the last step length (derived, not state)

    def _unbounded(self, v_s: float, travel: float) -> float:
        x = self.x_f if self.T_level > 0.0 else travel
        return _unbounded_F_ref(v_s, self.c_sky, self.F_nom, x, self.k_level, self.F_I, self._r)

    def F_ref(self, v_s: float, travel: float = 0.0) -> float:
        """(S1) for the body velocity v_s [m/s] and the suspension travel [m] now.

        With T_level > 0 the travel acts through the filter state x_f only (S3).
        """
        F = self._unbounded(v_s, travel)
        return self.F_min if F < self.F_min else self.F_max if F > self.F_max else F

    def advance(self, v_s: float, travel: float, h: float, dv_s: float = 0.0, dtravel: float = 0.0) -> None:
        """Advance (S2)-(S3) over h [s], the travel linear in time: travel + dtravel s [m].

        Exact for such a travel: with a = exp(-h/T), e0 = x_f - travel + dtravel T,
        x_f(h) = travel + dtravel (h - T) + e0 a and the integral of x_f over the
        step is travel h + dtravel (h^2/2 - T h) + e0 T (1 - a); with T_level = 0,
        x_f = travel. Conditional integration: F_I does not change while (S1) at
        the start of the step saturates in the direction the integral would drive
        it (F_I rising with F_ref at F_min, falling with F_ref at F_max). ``dv_s``
        only makes the signature that of the other library models (the states do
        not depend on v_s).
        """
        T = self.T_level
        if T > 0.0:
            if h != self._h:
                self._h, self._a = h, math.exp(-h / T)
            a = self._a
            e0 = self.x_f - travel + dtravel * T
            x_f = travel + dtravel * (h - T) + e0 * a
            area = travel * h + dtravel * (0.5 * h * h - T * h) + e0 * T * (1.0 - a)
        else:
            x_f = travel + dtravel * h
            area = (travel + 0.5 * dtravel * h) * h
        if self.ki_level != 0.0:
            dF = self.ki_level * area
            F = self._unbounded(v_s, travel)
            if not ((F < self.F_min and dF > 0.0) or (F > self.F_max and dF < 0.0)):
                b = self.F_level_max
                F_I = self.F_I + dF
                self.F_I = -b if F_I < -b else b if F_I > b else F_I
        self.x_f = x_f

    def get_state(self) -> list[float]:
        return [self.x_f, self.F_I]

    def set_state(self, s) -> None:
        self.x_f, self.F_I = (float(v) for v in s)
