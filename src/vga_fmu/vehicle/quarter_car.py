"""A quarter car with the VGA as its suspension actuator (docs/vehicle-integration.md).

Coordinates (all SI, up positive): z_s, z_u are the displacements of the body
(sprung mass m_s) and of the wheel (unsprung mass m_u) from the design position,
z_r the road height. The suspension travel is x = z_s - z_u (extension, i.e.
rebound, positive); the dynamic tyre deflection is z_r - z_u (compression
positive).

Mounting of the actuator (paper section II, Figs. 2-3). The actuator frame sits
on one mass and the wishbone end (length l, Table I) on the other; F_act acts
vertically at the wishbone end, whose vertical position relative to the frame is
l sin(alpha). With alpha = 0 at the design position (wishbone horizontal):

    l sin(alpha) = x,  alpha = asin(x / l)                                 (V1)

Sign: by (2) the load works against positive alpha (Q_nc = -F_load l cos alpha)
and F_act holds it, so F_act > 0 pushes body and wheel apart, and positive alpha
is an extension. Then c_eff of Fig. 4 (the drop of F_act as the wishbone end
rises, 4.2 kN/m at the design position) is a positive stiffness of the
mechanism with the arm held still. Under the force loop (32)-(34) it is not
a suspension stiffness: the controller turns the arm until F_act = F_ref again
(at alpha = 0.05 rad and F_ref = m_l g, F_act is 3402 N after 1 ms and
3433.0 N after 0.5 s), so the controlled actuator is a force source. What
holds the ride height is the passive spring k_s and, for a body carried by
the VGA alone (k_s = 0), the travel term of the suspension controller
(vga_fmu.vehicle.skyhook, (S1)-(S3)), fed with this model's ``travel`` output.

Motion ratio. Mounted with the motion ratio MR (its travel per unit wheel
travel; 1 by default, F_act at the wheel), the actuator's wishbone end moves
MR x and its force acts on the wheel as MR F_act (virtual work):

    l sin(alpha) = MR x,  alpha = asin(MR x / l),  wheel force MR F_act     (V1')

Equations of motion, with F_nom = m_l g the actuator force at the design
position (gamma = 0):

    m_s z_s'' = -k_s x - c_s x' + MR (F_act - F_nom)                       (V2)
    m_u z_u'' =  k_s x + c_s x' - MR (F_act - F_nom) + F_tyre_dyn          (V3)
    F_tyre_dyn = k_t (z_r - z_u) + c_t (z_r' - z_u')                       (V4)

Static load: the design position is the equilibrium with F_act = F_nom and
z_r = 0. There the actuator carries MR m_l g of the body weight m_s g and the
passive spring the rest, a preload F_k0 = m_s g - MR m_l g; with the defaults
m_s = m_l the passive spring carries none of it (it only adds stiffness
k_s) and the tyre carries (m_s + m_u) g. The static parts cancel in (V2)-(V4),
which hold for the deviations. A passive car is the same model with F_act held
at F_nom. The tyre is linear (it never lifts off); F_tyre_dyn below
-(m_s + m_u) g would mean lift-off.

Integration: the implicit trapezoidal rule (A-stable, second order), in equal
substeps of at most dt_vehicle, with the inputs linear in time over a step
(:mod:`vga_fmu.coupling`); the step matrices are computed once per substep
length. Standard library only (bundled in the QuarterCar FMU).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..parameters import ParameterGroup as _Group, check, default


@dataclass(frozen=True)
class QuarterCarParameters(_Group):
    """Quarter-car masses, suspension and tyre, and the actuator's wishbone and nominal load."""

    m_s: float = default("m_s")
    m_u: float = default("m_u")
    k_s: float = default("k_s")
    c_s: float = default("c_s")
    k_t: float = default("k_t")
    c_t: float = default("c_t")
    l: float = default("l")
    m_l: float = default("m_l")
    g: float = default("g")
    MR: float = default("MR")

    @property
    def F_nom(self) -> float:
        """Actuator force at the design position, m_l g [N] (eq. (15): gamma = 0)."""
        return self.m_l * self.g

    @property
    def F_k0(self) -> float:
        """Passive spring preload at the design position, (m_s - MR m_l) g [N]."""
        return (self.m_s - self.MR * self.m_l) * self.g

    @property
    def F_tyre_static(self) -> float:
        """Static tyre load (m_s + m_u) g [N]."""
        return (self.m_s + self.m_u) * self.g


def alpha_of_travel(x: float, l: float) -> float:
    """Wishbone angle from the suspension travel, (V1): asin(x / l) [rad].

    The argument is bounded to [-1, 1] (a travel beyond the wishbone length).
    """
    s = x / l
    return math.asin(-1.0 if s < -1.0 else 1.0 if s > 1.0 else s)


def state_matrices(p: QuarterCarParameters) -> tuple[list[list[float]], list[list[float]]]:
    """(A, B) of (V2)-(V4) for the state [z_s, v_s, z_u, v_u] and inputs
    u = [F_act - F_nom, z_r, z_r']: state' = A state + B u."""
    ms, mu, ks, cs, kt, ct, mr = p.m_s, p.m_u, p.k_s, p.c_s, p.k_t, p.c_t, p.MR
    A = [[0.0, 1.0, 0.0, 0.0],
         [-ks / ms, -cs / ms, ks / ms, cs / ms],
         [0.0, 0.0, 0.0, 1.0],
         [ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu]]
    B = [[0.0, 0.0, 0.0],
         [mr / ms, 0.0, 0.0],
         [0.0, 0.0, 0.0],
         [-mr / mu, kt / mu, ct / mu]]
    return A, B


def solve(M, R):
    """X with M X = R (Gauss-Jordan with partial pivoting; M square, R a list of rows)."""
    n = len(M)
    a = [list(M[i]) + list(R[i]) for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(a[r][c]))
        a[c], a[piv] = a[piv], a[c]
        d = a[c][c]
        a[c] = [v / d for v in a[c]]
        for r in range(n):
            if r != c and a[r][c] != 0.0:
                f = a[r][c]
                a[r] = [v - f * w for v, w in zip(a[r], a[c])]
    return [row[n:] for row in a]


def trapezoidal_matrices(A, B, h: float):
    """(Phi, Gamma) of the trapezoidal rule over h:
    x1 = Phi x0 + Gamma (u0 + u1), Phi = (I - hA/2)^-1 (I + hA/2), Gamma = (I - hA/2)^-1 B h/2."""
    n = len(A)
    lhs = [[(1.0 if i == j else 0.0) - 0.5 * h * A[i][j] for j in range(n)] for i in range(n)]
    rhs = [[(1.0 if i == j else 0.0) + 0.5 * h * A[i][j] for j in range(n)]
           + [0.5 * h * b for b in B[i]] for i in range(n)]
    X = solve(lhs, rhs)
    return [row[:n] for row in X], [row[n:] for row in X]


class QuarterCar:
    """The quarter car of (V1)-(V4): F_act and z_r in; travel, alpha, body and tyre signals out.

    Parameters
    ----------
    p : QuarterCarParameters
        Masses, suspension, tyre, wishbone length l and nominal load m_l.
    dt_vehicle : float
        Largest internal substep [s].

    Starts at rest at the design position.
    """

    def __init__(self, p: QuarterCarParameters | None = None, dt_vehicle: float = default("dt_vehicle")):
        self.p = p if p is not None else QuarterCarParameters()
        self.dt_vehicle = check("dt_vehicle", dt_vehicle)
        self.A, self.B = state_matrices(self.p)
        self._cache: dict[float, tuple] = {}
        self.z_s = self.v_s = self.z_u = self.v_u = 0.0

    def get_state(self) -> list[float]:
        return [self.z_s, self.v_s, self.z_u, self.v_u]

    def set_state(self, s) -> None:
        self.z_s, self.v_s, self.z_u, self.v_u = (float(v) for v in s)

    def evaluate(self, F_act: float, z_r: float, dz_r: float = 0.0) -> dict:
        """All outputs at the current instant for the inputs F_act [N], z_r [m], z_r' [m/s]."""
        p = self.p
        x, xd = self.z_s - self.z_u, self.v_s - self.v_u
        F_susp = -p.k_s * x - p.c_s * xd + p.MR * (F_act - p.F_nom)  # on the body, (V2)
        F_tyre = p.k_t * (z_r - self.z_u) + p.c_t * (dz_r - self.v_u)  # (V4)
        return {"alpha": alpha_of_travel(p.MR * x, p.l), "travel": x, "z_s": self.z_s, "z_u": self.z_u,
                "v_s": self.v_s, "a_s": F_susp / p.m_s, "tyre_deflection": z_r - self.z_u,
                "F_tyre_dyn": F_tyre}

    def _matrices(self, hs: float):
        m = self._cache.get(hs)
        if m is None:
            if len(self._cache) > 32:  # variable steps: keep the cache small
                self._cache.clear()
            m = self._cache[hs] = trapezoidal_matrices(self.A, self.B, hs)
        return m

    def advance(self, F_act: float, z_r: float, h: float, dF_act: float = 0.0, dz_r: float = 0.0) -> None:
        """Advance over h [s], the inputs linear in time: F_act + dF_act s [N], z_r + dz_r s [m]."""
        n = max(1, math.ceil(h / self.dt_vehicle - 1e-9))
        hs = h / n
        Phi, Gam = self._matrices(hs)
        F0 = self.p.F_nom
        x = [self.z_s, self.v_s, self.z_u, self.v_u]
        for j in range(n):
            s0, s1 = j * hs, (j + 1) * hs
            us = (F_act + dF_act * s0 - F0 + F_act + dF_act * s1 - F0,
                  z_r + dz_r * s0 + z_r + dz_r * s1, 2.0 * dz_r)  # u0 + u1
            x = [sum(P[i] * x[i] for i in range(4)) + sum(G[k] * us[k] for k in range(3))
                 for P, G in zip(Phi, Gam)]
        self.z_s, self.v_s, self.z_u, self.v_u = x
