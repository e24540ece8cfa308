"""String/spring geometry and the steady-state actuator force (paper section II).

Coordinates q = [alpha, gamma]: alpha is the wishbone angle (imposed by the
vehicle), gamma the arm angle. All functions take plain floats and a
:class:`~vga_fmu.parameters.Geometry`; standard library only (bundled in FMUs).

Consistent form of (7) (docs/model.md, "Equation (7)"): the squared norm of the
vector (6) is

    l_s^2 = l_b^2 + 2 l_a^2 (1 - cos a) + 2 l_a l_b sin g (1 - cos a)
            + h0^2 - 2 h0 sin a (l_a + l_b sin g),

which differs from the printed (7) by the factors 2 lost in the PDF; with it,
a1 and a2 of (10) are exactly 1/2 d(l_s^2)/d(alpha) and 1/2 d(l_s^2)/d(gamma).
With u = l_a + l_b sin g and v = l_a (1 - cos a) - h0 sin a the three factor as

    l_s^2 = l_b^2 + h0^2 + 2 u v,   a1 = u (l_a sin a - h0 cos a),   a2 = l_b cos g v,

the form evaluated here (one pass, shared subexpressions).
"""

from __future__ import annotations

import math

from .parameters import Geometry


def r_string(alpha: float, gamma: float, p: Geometry) -> tuple[float, float, float]:
    """String vector r_h - r_s in the frame e_F, eq. (6) [m]."""
    sa, ca = math.sin(alpha), math.cos(alpha)
    sg, cg = math.sin(gamma), math.cos(gamma)
    return (
        -p.l_b * cg,
        p.l_a * (1.0 - ca) - p.l_b * sg * ca,
        p.h0 - p.l_b * sg * sa - p.l_a * sa,
    )


def _terms(alpha: float, gamma: float, p: Geometry) -> tuple[float, float, float]:
    """(l_s^2, a1, a2) of (7) and (10) in the factored form of the module docstring."""
    return _terms_of(alpha, gamma, p.l_a, p.l_b, p.h0)


def _terms_of(alpha: float, gamma: float, la: float, lb: float, h0: float) -> tuple[float, float, float]:
    """:func:`_terms` with the geometry as plain floats (the typed kernel)."""
    sa, ca, sg = math.sin(alpha), math.cos(alpha), math.sin(gamma)
    u = la + lb * sg
    v = la * (1.0 - ca) - h0 * sa
    return lb * lb + h0 * h0 + 2.0 * u * v, u * (la * sa - h0 * ca), lb * math.cos(gamma) * v


def l_s(alpha: float, gamma: float, p: Geometry) -> float:
    """String length |r_string|, eq. (4) with the consistent closed form of (7) [m]."""
    return math.sqrt(_terms(alpha, gamma, p)[0])


def a1(alpha: float, gamma: float, p: Geometry) -> float:
    """a1 = 1/2 d(l_s^2)/d(alpha), eq. (10) [m^2]."""
    return _terms(alpha, gamma, p)[1]


def a2(alpha: float, gamma: float, p: Geometry) -> float:
    """a2 = 1/2 d(l_s^2)/d(gamma), eq. (10) [m^2]."""
    return _terms(alpha, gamma, p)[2]


def spring_compression(alpha: float, gamma: float, p: Geometry) -> float:
    """Spring compression epsilon = l_s - l_s0, eq. (4) [m]."""
    return l_s(alpha, gamma, p) - p.l_s0


def potential_energy(alpha: float, gamma: float, p: Geometry) -> float:
    """Spring potential energy V = c_a eps^2 / 2 + F_s0 eps, eq. (3) [J]."""
    return _V_of(_terms(alpha, gamma, p)[0], p.l_s0, p.c_a, p.F_s0)


def _V_of(ls2: float, l_s0: float, c_a: float, F_s0: float) -> float:
    """:func:`potential_energy` from l_s^2 of (7) and the spring's constants as plain floats (the typed
    kernel): eps = l_s - l_s0 of (4), V of (3)."""
    eps = math.sqrt(ls2) - l_s0
    return 0.5 * c_a * eps * eps + F_s0 * eps


def spring_force(alpha: float, gamma: float, p: Geometry) -> float:
    """Force in the spring (and string) F_s0 + c_a eps, from (3) [N]."""
    return p.F_s0 + p.c_a * spring_compression(alpha, gamma, p)


def dV_dq(alpha: float, gamma: float, p: Geometry) -> tuple[float, float]:
    """Gradient of V with respect to q = [alpha, gamma], eq. (9) [N.m].

    dV/dq_j = F_s0 a_j / l_s + c_a a_j (1 - l_s0 / l_s).
    """
    ls = l_s(alpha, gamma, p)
    k = p.F_s0 / ls + p.c_a * (1.0 - p.l_s0 / ls)
    return k * a1(alpha, gamma, p), k * a2(alpha, gamma, p)


def F_act(alpha: float, gamma: float, p: Geometry) -> float:
    """Steady-state actuator force at the wishbone end, eq. (11) [N].

    F_act = -(dV/dalpha) / (l cos alpha).
    """
    return -dV_dq(alpha, gamma, p)[0] / (p.l * math.cos(alpha))


def M_d(alpha: float, gamma: float, p: Geometry) -> float:
    """Disturbance moment of the spring on the arm, eq. (12) [N.m].

    M_d = -dV/dgamma, so that J_r gamma_ddot = M + M_d (16).
    """
    return -dV_dq(alpha, gamma, p)[1]


def c_eff(alpha: float, gamma: float, p: Geometry) -> float:
    """Effective actuator stiffness of Fig. 4 (right) [N/m].

    c_eff = -dF_act / d(l sin alpha) = -(dF_act/dalpha) / (l cos alpha): the
    drop of the actuator force as the wishbone end rises, positive like a
    spring rate (about 1-6 N/mm for Table I). The derivative of (11) is
    analytic: with S = F_s0 + c_a (l_s - l_s0) and G = S a1 / l_s,
    dG/dalpha = c_a a1^2 / l_s^2 + S (da1/dalpha) / l_s - S a1^2 / l_s^3 and
    da1/dalpha = (l_a + l_b sin gamma)(l_a cos alpha + h0 sin alpha).
    """
    ca, sa, sg = math.cos(alpha), math.sin(alpha), math.sin(gamma)
    ls = l_s(alpha, gamma, p)
    A1 = a1(alpha, gamma, p)
    S = p.F_s0 + p.c_a * (ls - p.l_s0)
    dA1 = (p.l_a + p.l_b * sg) * (p.l_a * ca + p.h0 * sa)
    G = S * A1 / ls
    dG = p.c_a * A1 * A1 / (ls * ls) + S * dA1 / ls - S * A1 * A1 / (ls * ls * ls)
    dF = -dG / (p.l * ca) - G * sa / (p.l * ca * ca)
    return -dF / (p.l * ca)


def force_range(alpha: float, p: Geometry, gamma_max: float) -> tuple[float, float]:
    """The forces the actuator can reach at the wishbone angle alpha, (F_min, F_max) [N].

    The working range of Fig. 7 at one alpha: F_act of (11) at the ends of the
    arm's range gamma in [-gamma_max, gamma_max] (the bound (34) on the arm
    angle reference). F_act rises with gamma on [-pi/2, pi/2] (Fig. 4: the
    string's lever grows with l_a + l_b sin gamma) and falls beyond, so the
    ends are taken at +-min(gamma_max, pi/2). For Table I at alpha = 0:
    1144.5 N to 5722.5 N around the static load m_l g = 3433.5 N.
    """
    g = min(gamma_max, 0.5 * math.pi)
    return F_act(alpha, -g, p), F_act(alpha, g, p)


def gamma_of_F(F: float, alpha: float, p: Geometry, gamma_max: float) -> tuple[float, bool]:
    """The arm angle at which (11) gives the force F [N] at the wishbone angle alpha [rad].

    The inverse of F_act in gamma, by bisection on [-gamma_max, gamma_max]
    (F_act rises with gamma there, Fig. 4: the string's lever grows with
    l_a + l_b sin gamma), to the last bit. Returns ``(gamma, inside)``; for a
    force outside F_act(alpha, +-gamma_max) the nearer bound and False.
    """
    lo, hi = -gamma_max, gamma_max
    F_lo, F_hi = F_act(alpha, lo, p), F_act(alpha, hi, p)
    if F <= F_lo or F >= F_hi:
        return (lo, F == F_lo) if F <= F_lo else (hi, F == F_hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        F_mid = F_act(alpha, mid, p)
        if F_mid == F:
            return mid, True
        if F_mid < F:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), True


class Kinematics:
    """The kinematic model of section II as one object: outputs from (alpha, gamma).

    Parameters
    ----------
    p : Geometry
        Table I geometry (validated on construction).
    """

    OUTPUTS = ("F_act", "M_d", "l_s", "F_spring", "c_eff")

    def __init__(self, p: Geometry | None = None):
        self.p = p if p is not None else Geometry()
        p = self.p  # as plain floats (p is frozen)
        self._la, self._lb, self._h0, self._l = p.l_a, p.l_b, p.h0, p.l
        self._c_a, self._l_s0, self._F_s0 = p.c_a, p.l_s0, p.F_s0

    def potential(self, alpha: float, gamma: float) -> float:
        """:func:`potential_energy` [J], the spring's V of (3), with the geometry as plain floats."""
        ls2, A1, A2 = _terms_of(alpha, gamma, self._la, self._lb, self._h0)
        return _V_of(ls2, self._l_s0, self._c_a, self._F_s0)

    def get_state(self) -> list[float]:
        """The kinematic model is algebraic: no state."""
        return []

    def set_state(self, s) -> None:
        if len(s):
            raise ValueError("Kinematics has no state")

    def _forces(self, alpha: float, gamma: float) -> tuple[float, float, float, float]:
        ls2, A1, A2 = _terms_of(alpha, gamma, self._la, self._lb, self._h0)
        ls = math.sqrt(ls2)
        S = self._F_s0 + self._c_a * (ls - self._l_s0)
        k = S / ls  # equals F_s0/l_s + c_a (1 - l_s0/l_s), eq. (9)
        return -k * A1 / (self._l * math.cos(alpha)), -k * A2, ls, S

    def forces(self, alpha: float, gamma: float) -> tuple[float, float]:
        """(F_act, M_d) at (alpha, gamma), eqs. (11), (12): what the cascade needs."""
        F, Md, _, _ = self._forces(alpha, gamma)
        return F, Md

    def force_range(self, alpha: float, gamma_max: float) -> tuple[float, float]:
        """(F_min, F_max) at alpha [N]: :func:`force_range` (Fig. 7, (11)) on the typed kernel."""
        g = min(gamma_max, 0.5 * math.pi)
        return self._forces(alpha, -g)[0], self._forces(alpha, g)[0]

    def evaluate(self, alpha: float, gamma: float) -> tuple[float, float, float, float, float]:
        """(F_act, M_d, l_s, F_spring, c_eff) at (alpha, gamma), eqs. (4)-(12)."""
        return self._forces(alpha, gamma) + (c_eff(alpha, gamma, self.p),)
