"""A full vehicle with four VGA corners: the 7-degree-of-freedom ride model
(docs/full-vehicle.md).

Degrees of freedom (all SI, small angles, deviations from the design position):
body heave z (at the centre of gravity, up positive), pitch theta (about the
lateral axis, positive nose down, ISO 8855), roll phi (about the longitudinal
axis, positive left side up), and the vertical displacements z_u,i of the four
unsprung masses, i = FL, FR, RL, RR. Body axes: x forward, y left. Corner i sits
at (x_i, y_i) = (a, t_f/2), (a, -t_f/2), (-b, t_r/2), (-b, -t_r/2) from the
centre of gravity (a, b: centre of gravity to front and rear axle; t_f, t_r:
tracks).

Corner kinematics, per corner exactly as in :mod:`vga_fmu.vehicle.quarter_car`:

    z_b,i = z - x_i theta + y_i phi                     body point above wheel i   (F1)
    s_i   = z_b,i - z_u,i                               suspension travel          (F2)

The VGA is mounted at each corner as in the quarter car: frame on the body,
wishbone end (length l, Table I) on the wheel carrier, with the motion ratio
MR (its travel per unit wheel travel, 1 by default: F_act at the wheel centre);
k_s, c_s and k_arb are wheel rates:

    alpha_i = asin(MR s_i / l),  wheel force of the actuator MR F_act,i    (F3)

Forces on the body at corner i (the wheel gets the opposite), with the
anti-roll bars acting on the travel difference of an axle:

    F_arb,FL = -k_arb,f (s_FL - s_FR) = -F_arb,FR,  likewise rear with k_arb,r   (F4)
    F_i = -k_s s_i - c_s s_i' + MR (F_act,i - F_nom) + F_arb,i                    (F5)

with F_nom = m_l g, the actuator force at the design position (gamma = 0).

Suspension geometry. The manoeuvre accelerations a_x (forward positive, so
braking is negative) and a_y (to the left positive) act on the sprung mass m
at the centre-of-gravity height h above the ground. The tyres' lateral forces
reach the body through the links at the roll centres (heights h_rc,f, h_rc,r
above the ground), the longitudinal ones at the pitch centre (height h_pc:
anti-dive and anti-lift h_pc / h). Of the sprung mass's lateral load transfer
m a_y h, the part m a_y (h - h_rc) passes through the springs, bars and
actuators (it rolls the body); the rest, m_f a_y h_rc,f at the front and
m_r a_y h_rc,r at the rear (m_f = m b / L, m_r = m a / L the axle shares of the
sprung mass), goes through the links straight to the wheels as the vertical
forces

    F_geo,i = sgn(y_i) m_ax a_y h_rc,ax / t_ax + sgn(x_i) m a_x h_pc / (2 L)     (F12)

on wheel i (up positive: the inner wheels are lifted, the outer pressed down;
under braking the front wheels are pressed down, the rear lifted), with
h_rc = (b h_rc,f + a h_rc,r) / L the sprung-mass weighted roll-centre height.
Tilted by phi or theta about the centres, the body's weight adds the moment
m g (h - h_rc) phi or m g (h - h_pc) theta. Roll and pitch centres at the
ground (h_rc,f = h_rc,r = h_pc = 0) are the worst case for the actuators: the
whole load transfer then passes through the suspension.

Equations of motion:

    m z''          = sum_i F_i                                                   (F6)
    I_yy theta''   = -sum_i x_i F_i - m (h - h_pc) a_x + m g (h - h_pc) theta    (F7)
    I_xx phi''     =  sum_i y_i F_i + m (h - h_rc) a_y + m g (h - h_rc) phi      (F8)
    m_u z_u,i''    = -F_i + F_tyre,i + F_geo,i                                   (F9)
    F_tyre,i       = k_t (z_r,i - z_u,i) + c_t (z_r,i' - z_u,i')                 (F10)

Outputs besides these: heave acceleration at the centre of gravity z'' and at
the driver's seat (x_s, y_s)

    a_seat = z'' - x_s theta'' + y_s phi''                                       (F11)

the dynamic tyre loads F_tyre,i (static part excluded; below -W_i, the static
tyre load, a tyre would lift off: the linear tyre never does), and the travel
rates s_i' at the wheel (what a wheel-mounted electromagnetic actuator's back
EMF sees; one mounted with a motion ratio sees MR s_i').

Static load (the design position is the equilibrium with F_act,i = F_nom, a
flat road and a_x = a_y = 0): the body weight splits as W_s,f = m g b / (2 L)
per front corner and W_s,r = m g a / (2 L) per rear corner (L = a + b); the
actuator carries F_nom of it, the passive spring the rest (its preload); the
tyre carries W_s + m_u g. With a motion ratio MR the actuator's share at the
wheel is MR F_nom and the spring carries W_s - MR F_nom. The static parts
cancel in (F5)-(F10), which hold for the deviations.

Simplifications (stated in docs/full-vehicle.md): linear, small angles; fixed
roll and pitch centres (no jacking: the lateral forces split equally between
left and right, so the links' vertical forces add no heave; one pitch centre
for braking and acceleration alike); no lateral or
longitudinal body motion, no tyre lateral or longitudinal dynamics (a_x, a_y
are inputs; the unsprung masses' own load transfer goes to the tyres directly
and is not modelled); the same corner (k_s, c_s, m_u, k_t, c_t) front and rear;
rotations about axes through the centre of gravity.

Integration: the implicit trapezoidal rule (A-stable, second order), in equal
substeps of at most dt_vehicle, with the inputs linear in time over a step
(:mod:`vga_fmu.coupling`), as QuarterCar. The substeps of one step length are
composed once into one affine map of the state and the inputs (exactly the
substep recursion, to rounding), so a step costs one 14 x 34 product.
Standard library only (bundled in the FullCar FMU).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from operator import mul

from ..linear import affine, dot
from ..parameters import ParameterGroup as _Group, check, default
from .quarter_car import alpha_of_travel, trapezoidal_matrices
from .quarter_car import solve as _solve

#: corner names, in the order of every per-corner list
CORNERS = ("FL", "FR", "RL", "RR")
#: number of inputs of :meth:`FullCar.advance`: F_act x4, z_r x4, a_x, a_y
N_INPUTS = 10
#: the outputs :meth:`FullCar.state_outputs` gives, in its order
STATE_OUTPUTS = (("z", "v_z", "pitch", "pitch_rate", "roll", "roll_rate")
                 + tuple(f"{k}_{c}" for k in ("travel", "travel_rate", "alpha") for c in CORNERS))
#: the outputs :meth:`FullCar.direct_outputs` gives, in its order
DIRECT_OUTPUTS = ("a_z", "a_seat") + tuple(f"F_tyre_dyn_{c}" for c in CORNERS)


@dataclass(frozen=True)
class FullCarParameters(_Group):
    """Body, axle geometry, anti-roll bars and seat of the full car; the corners as the quarter car."""

    m_body: float = default("m_body")
    I_xx: float = default("I_xx")
    I_yy: float = default("I_yy")
    a_f: float = default("a_f")
    b_r: float = default("b_r")
    t_f: float = default("t_f")
    t_r: float = default("t_r")
    h_cg: float = default("h_cg")
    k_arb_f: float = default("k_arb_f")
    k_arb_r: float = default("k_arb_r")
    h_rc_f: float = default("h_rc_f")
    h_rc_r: float = default("h_rc_r")
    h_pc: float = default("h_pc")
    x_seat: float = default("x_seat")
    y_seat: float = default("y_seat")
    m_u: float = default("m_u")
    k_s: float = default("k_s")
    c_s: float = default("c_s")
    k_t: float = default("k_t")
    c_t: float = default("c_t")
    l: float = default("l")
    m_l: float = default("m_l")
    g: float = default("g")
    MR: float = default("MR")

    def _check_relations(self):
        for name in ("h_rc_f", "h_rc_r", "h_pc"):
            if not getattr(self, name) < self.h_cg:
                raise ValueError(f"parameter {name} = {getattr(self, name)!r}: must be below h_cg = "
                                 f"{self.h_cg!r} (a centre above the centre of gravity turns the body's "
                                 "load transfer round)")

    @property
    def wheelbase(self) -> float:
        return self.a_f + self.b_r

    @property
    def F_nom(self) -> float:
        """Actuator force at the design position, m_l g [N]."""
        return self.m_l * self.g

    @property
    def h_rc(self) -> float:
        """Sprung-mass weighted roll-centre height (b h_rc,f + a h_rc,r) / L [m], (F8)."""
        return (self.b_r * self.h_rc_f + self.a_f * self.h_rc_r) / self.wheelbase

    @property
    def roll_arm(self) -> float:
        """h - h_rc: the arm of the lateral load transfer through the suspension [m], (F8)."""
        return self.h_cg - self.h_rc

    @property
    def pitch_arm(self) -> float:
        """h - h_pc: the arm of the longitudinal load transfer through the suspension [m], (F7)."""
        return self.h_cg - self.h_pc

    @property
    def geometric_forces(self) -> tuple[tuple[float, float], ...]:
        """(per a_y, per a_x) of F_geo,i on the wheels FL, FR, RL, RR [N/(m/s2)], (F12)."""
        L, m = self.wheelbase, self.m_body
        ay_f = m * self.b_r / L * self.h_rc_f / self.t_f
        ay_r = m * self.a_f / L * self.h_rc_r / self.t_r
        ax = m * self.h_pc / (2 * L)
        return ((ay_f, ax), (-ay_f, ax), (ay_r, -ax), (-ay_r, -ax))

    @property
    def corners(self) -> tuple[tuple[float, float], ...]:
        """(x_i, y_i) of FL, FR, RL, RR from the centre of gravity [m]."""
        a, b, tf, tr = self.a_f, self.b_r, self.t_f, self.t_r
        return ((a, 0.5 * tf), (a, -0.5 * tf), (-b, 0.5 * tr), (-b, -0.5 * tr))

    @property
    def static_body_loads(self) -> tuple[float, ...]:
        """W_s,i: the body weight on each corner's suspension [N] (front m g b / 2L, rear m g a / 2L)."""
        L = self.wheelbase
        wf, wr = self.m_body * self.g * self.b_r / (2 * L), self.m_body * self.g * self.a_f / (2 * L)
        return (wf, wf, wr, wr)

    @property
    def static_tyre_loads(self) -> tuple[float, ...]:
        """W_i = W_s,i + m_u g: the static tyre loads [N]."""
        return tuple(w + self.m_u * self.g for w in self.static_body_loads)

    @property
    def spring_preloads(self) -> tuple[float, ...]:
        """W_s,i - MR F_nom: what the passive spring carries at the design position [N]."""
        return tuple(w - self.MR * self.F_nom for w in self.static_body_loads)


def travel_vectors(p: FullCarParameters) -> list[list[float]]:
    """e_i with s_i = e_i . q, q = [z, theta, phi, z_u FL, FR, RL, RR], (F1)-(F2).

    A force F between body and wheel at corner i (on the body, up) has the
    generalized force F e_i (virtual work F ds_i), which is (F5)-(F9).
    """
    es = []
    for i, (x, y) in enumerate(p.corners):
        e = [1.0, -x, y, 0.0, 0.0, 0.0, 0.0]
        e[3 + i] = -1.0
        es.append(e)
    return es


def second_order_matrices(p: FullCarParameters):
    """(M, K, C, Bq) of M q'' + C q' + K q = Bq u for u = [dF x4, z_r x4, z_r' x4, a_x, a_y], (F4)-(F10)."""
    n = 7
    es = travel_vectors(p)
    K = [[0.0] * n for _ in range(n)]
    C = [[0.0] * n for _ in range(n)]

    def add(Mx, e, k):
        for r in range(n):
            if e[r]:
                for c in range(n):
                    Mx[r][c] += k * e[r] * e[c]

    for e in es:
        add(K, e, p.k_s)
        add(C, e, p.c_s)
    for (il, ir), k in (((0, 1), p.k_arb_f), ((2, 3), p.k_arb_r)):
        add(K, [a - b for a, b in zip(es[il], es[ir])], k)
    for i in range(4):
        K[3 + i][3 + i] += p.k_t
        C[3 + i][3 + i] += p.c_t
    mg = p.m_body * p.g
    K[1][1] -= mg * p.pitch_arm  # (F7): the tilted weight
    K[2][2] -= mg * p.roll_arm  # (F8)
    M = [p.m_body, p.I_yy, p.I_xx] + [p.m_u] * 4
    Bq = [[0.0] * 14 for _ in range(n)]
    for i, (e, (g_y, g_x)) in enumerate(zip(es, p.geometric_forces)):
        for r in range(n):
            Bq[r][i] = p.MR * e[r]  # dF_i at the wheel, (F5)
        Bq[3 + i][4 + i] = p.k_t  # z_r,i
        Bq[3 + i][8 + i] = p.c_t  # z_r,i'
        Bq[3 + i][12] = g_x  # F_geo,i, (F9), (F12)
        Bq[3 + i][13] = g_y
    Bq[1][12] = -p.m_body * p.pitch_arm  # a_x, (F7)
    Bq[2][13] = p.m_body * p.roll_arm  # a_y, (F8)
    return M, K, C, Bq


def state_matrices(p: FullCarParameters):
    """(A, B) for the state [q, q'] (14) and u as in :func:`second_order_matrices`: x' = A x + B u."""
    M, K, C, Bq = second_order_matrices(p)
    n = 7
    A = [[0.0] * 14 for _ in range(14)]
    B = [[0.0] * 14 for _ in range(14)]
    for r in range(n):
        A[r][n + r] = 1.0
        for c in range(n):
            A[n + r][c] = -K[r][c] / M[r]
            A[n + r][n + c] = -C[r][c] / M[r]
        for c in range(14):
            B[n + r][c] = Bq[r][c] / M[r]
    return A, B


def static_deflection(p: FullCarParameters, u) -> list[float]:
    """q with K q = Bq u (the static response to constant inputs u, z_r' = 0) [m, rad]."""
    _, K, _, Bq = second_order_matrices(p)
    rhs = [[sum(b * v for b, v in zip(row, u))] for row in Bq]
    return [r[0] for r in _solve(K, rhs)]


def _composed_map(A, B, h: float, dt_vehicle: float):
    """(P, G) of :meth:`FullCar._step_map`: the trapezoidal substeps of at most dt_vehicle over h composed."""
    n = max(1, math.ceil(h / dt_vehicle - 1e-9))
    hs = h / n
    Phi, Gam = trapezoidal_matrices(A, B, hs)

    def run(x, w):
        u0, du = w[:10], w[10:]
        for j in range(n):
            s0, s1 = j * hs, (j + 1) * hs
            us = ([u0[k] + du[k] * s0 + u0[k] + du[k] * s1 for k in range(8)]
                  + [2.0 * du[k] for k in range(4, 8)]  # z_r' = the slope of z_r
                  + [u0[k] + du[k] * s0 + u0[k] + du[k] * s1 for k in (8, 9)])
            x = [sum(map(mul, P, x)) + sum(map(mul, G, us)) for P, G in zip(Phi, Gam)]
        return x

    zero_w = [0.0] * 20
    cols_x = [run([1.0 if r == c else 0.0 for r in range(14)], zero_w) for c in range(14)]
    cols_w = [run([0.0] * 14, [1.0 if r == c else 0.0 for r in range(20)]) for c in range(20)]
    return [tuple(col[r] for col in cols_x) for r in range(14)], [tuple(col[r] for col in cols_w) for r in range(14)]


class FullCar:
    """The full car of (F1)-(F11): four actuator forces, four road heights, a_x and a_y in.

    Parameters
    ----------
    p : FullCarParameters
    dt_vehicle : float
        Largest internal substep [s].

    Starts at rest at the design position. State: [q (7), q' (7)].
    ``advance(*u0, h, *du)`` with u0, du the 10 inputs [F_act FL..RR, z_r FL..RR, a_x, a_y]
    and their slopes over the step (the protocol of :class:`vga_fmu.coupling.Coupled`).
    """

    def __init__(self, p: FullCarParameters | None = None, dt_vehicle: float = default("dt_vehicle")):
        self.p = p if p is not None else FullCarParameters()
        self.dt_vehicle = check("dt_vehicle", dt_vehicle)
        self.A, self.B = state_matrices(self.p)
        self._A_acc, self._B_acc = self.A[7:10], self.B[7:10]  # the body's accelerations (direct_outputs)
        self.x = [0.0] * 14
        self._cache: dict[float, tuple] = {}
        self._es = travel_vectors(self.p)
        p = self.p  # the parameters the per-step methods read, held as plain floats
        self._F0, self._k_t, self._c_t, self._MR, self._l = p.F_nom, p.k_t, p.c_t, p.MR, p.l
        self._x_seat, self._y_seat = p.x_seat, p.y_seat

    def get_state(self) -> list[float]:
        return list(self.x)

    def set_state(self, s) -> None:
        s = [float(v) for v in s]
        if len(s) != 14:
            raise ValueError(f"FullCar state has 14 values, got {len(s)}")
        self.x = s

    def _u(self, F_act, z_r, dz_r, a_x, a_y) -> list[float]:
        F0 = self.p.F_nom
        return [f - F0 for f in F_act] + list(z_r) + list(dz_r) + [a_x, a_y]

    def evaluate(self, F_act, z_r, dz_r=(0.0, 0.0, 0.0, 0.0), a_x: float = 0.0, a_y: float = 0.0) -> dict:
        """All outputs now for the inputs (per-corner sequences F_act [N], z_r [m], z_r' [m/s]; a_x, a_y [m/s2])."""
        z, v_z, pitch, pitch_rate, roll, roll_rate, *corner = self.state_outputs()
        a_z, a_seat, *F_t = self.direct_outputs(F_act, z_r, dz_r, a_x, a_y)
        y = {"z": z, "v_z": v_z, "a_z": a_z, "pitch": pitch, "pitch_rate": pitch_rate,
             "roll": roll, "roll_rate": roll_rate, "a_seat": a_seat}
        for i, c in enumerate(CORNERS):
            y[f"travel_{c}"] = corner[i]
            y[f"travel_rate_{c}"] = corner[4 + i]
            y[f"alpha_{c}"] = corner[8 + i]
            y[f"F_tyre_dyn_{c}"] = F_t[i]
        return y

    def state_outputs(self) -> tuple:
        """The outputs of the state alone, named in :data:`STATE_OUTPUTS`: the body's heave, pitch and
        roll and their rates, then per corner the travels (F5), their rates and the wishbone angles (V1)."""
        x = self.x
        q, v = x[:7], x[7:]
        e0, e1, e2, e3 = self._es
        s0, s1, s2, s3 = dot(e0, q), dot(e1, q), dot(e2, q), dot(e3, q)
        MR, l = self._MR, self._l
        return (q[0], v[0], q[1], v[1], q[2], v[2], s0, s1, s2, s3, dot(e0, v), dot(e1, v), dot(e2, v), dot(e3, v),
                alpha_of_travel(MR * s0, l), alpha_of_travel(MR * s1, l), alpha_of_travel(MR * s2, l),
                alpha_of_travel(MR * s3, l))

    def direct_outputs(self, F_act, z_r, dz_r, a_x: float, a_y: float) -> tuple:
        """The outputs that depend directly on the inputs, named in :data:`DIRECT_OUTPUTS`: the heave
        acceleration at the centre of gravity and at the seat, and the dynamic tyre loads."""
        x = self.x
        F0 = self._F0
        u = [F_act[0] - F0, F_act[1] - F0, F_act[2] - F0, F_act[3] - F0, *z_r, *dz_r, a_x, a_y]  # as _u
        z2, th2, ph2 = affine(self._A_acc, x, self._B_acc, u)  # rows 7-9 of x' = A x + B u
        k_t, c_t = self._k_t, self._c_t
        return (z2, z2 - self._x_seat * th2 + self._y_seat * ph2,
                k_t * (z_r[0] - x[3]) + c_t * (dz_r[0] - x[10]), k_t * (z_r[1] - x[4]) + c_t * (dz_r[1] - x[11]),
                k_t * (z_r[2] - x[5]) + c_t * (dz_r[2] - x[12]), k_t * (z_r[3] - x[6]) + c_t * (dz_r[3] - x[13]))

    def _step_map(self, h: float):
        """(P, G): x(h) = P x0 + G w over a step h, w = [u0' (10), du (10)] with
        u0' = [F_act - F_nom x4, z_r x4, a_x, a_y]: the trapezoidal substeps composed (cached per h)."""
        m = self._cache.get(h)
        if m is not None:
            return m
        if len(self._cache) > 32:
            self._cache.clear()
        m = self._cache[h] = _composed_map(self.A, self.B, h, self.dt_vehicle)
        return m

    def advance(self, *args) -> None:
        """Advance over h: ``advance(*u0, h, *du)``, u0 and du the 10 inputs and their slopes."""
        u0, h, du = args[:N_INPUTS], float(args[N_INPUTS]), args[N_INPUTS + 1:]
        if len(du) != N_INPUTS:
            raise TypeError(f"advance takes {N_INPUTS} inputs, h and {N_INPUTS} slopes")
        P, G = self._step_map(h)
        F0 = self._F0
        w = [f - F0 for f in u0[:4]] + list(u0[4:]) + list(du)
        x = self.x
        self.x = affine(P, x, G, w)

    def step(self, F_act, z_r, a_x, a_y, h, dF_act=(0.0,) * 4, dz_r=(0.0,) * 4, da_x=0.0, da_y=0.0) -> None:
        """:meth:`advance` with named per-corner inputs (library use)."""
        self.advance(*F_act, *z_r, a_x, a_y, h, *dF_act, *dz_r, da_x, da_y)


def roll_stiffness(p: FullCarParameters) -> float:
    """Total roll stiffness [N.m/rad] of springs, bars and tyres (each axle's suspension in series
    with its tyres): sum over axles of 1 / (1 / (k_s t^2/2 + k_arb t^2) + 1 / (k_t t^2/2))."""
    total = 0.0
    for t, k_arb in ((p.t_f, p.k_arb_f), (p.t_r, p.k_arb_r)):
        k_susp = p.k_s * t * t / 2 + k_arb * t * t
        k_tyre = p.k_t * t * t / 2
        total += 1.0 / (1.0 / k_susp + 1.0 / k_tyre)
    return total


def steady_roll(p: FullCarParameters, a_y: float) -> float:
    """Steady roll angle under a_y with F_act = F_nom [rad], (F8)-(F10) and (F12) at rest:

        phi = (m a_y (h - h_rc) + sum_ax G_ax k_susp / (k_susp + k_tyre)) / (K_phi - m g (h - h_rc))

    per axle k_susp = k_s t^2/2 + k_arb t^2, k_tyre = k_t t^2/2, G_ax = m_ax a_y h_rc,ax the moment
    the links put on the wheels (it rolls the body through the tyres), K_phi = :func:`roll_stiffness`.
    With the centres at the ground: m h a_y / (K_phi - m g h).
    """
    L, m = p.wheelbase, p.m_body
    extra = 0.0
    for t, k_arb, m_ax, h_rc in ((p.t_f, p.k_arb_f, m * p.b_r / L, p.h_rc_f),
                                 (p.t_r, p.k_arb_r, m * p.a_f / L, p.h_rc_r)):
        k_susp = p.k_s * t * t / 2 + k_arb * t * t
        extra += m_ax * a_y * h_rc * k_susp / (k_susp + p.k_t * t * t / 2)
    return (m * a_y * p.roll_arm + extra) / (roll_stiffness(p) - m * p.g * p.roll_arm)
