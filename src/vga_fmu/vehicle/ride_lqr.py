"""The LQR ride law of the full car, designed from the car's and the actuator's parameters
(FullCarControl's model mode; docs/full-vehicle.md, "Model-based ride control"). Standard
library only: the FullCarController FMU computes it at initialisation.

Design model (28 states x = [q (7), q' (7), z_r (4), F (4), x_w (6)]): the linear car of
:mod:`vga_fmu.vehicle.full_car` ((F1)-(F10), :func:`~vga_fmu.vehicle.full_car.state_matrices`);
the four road heights as white-noise velocities through a slow leak, z_r' = -eps z_r + w with
eps = 2 pi n_min V_d (the ISO 8608 band's lower edge at the design speed V_d); the actuators'
force loops as first-order lags of the force bandwidth f_act,

    F' = omega_act (F_ref - F),  omega_act = 2 pi f_act                                      (L1)

and the seat acceleration a_seat (F11) through Wk of ISO 2631-1 without its 100 Hz band limit
(sections (W1), (W3), (W4) of :mod:`vga_fmu.vehicle.comfort` in controllable canonical form,
states in m and m/s; no feed-through), output a_wk. Cost, with the scales a_0 = 1 m/s2, s_0 =
0.01 m, the static corner load F_0 = m_l g:

    J = int a_wk^2 / a_0^2 + w_s sum r_s,i s_i^2 / s_0^2 + w_t sum F_tyre,i^2 / F_0^2
            + rho sum (F_ref,i - F_nom)^2 / F_0^2 dt                                           (L2)

(r_s,i = 1 at the front corners and r_s,rear at the rear ones: the rear travels' share of the
travel weight)

rho, the force weight, is the trade-off's main weight; w_s, w_t the travel and tyre-load weights
(:func:`vga_fmu.vehicle.ride_design.design` chooses them so that the linear model keeps travel and
tyre load within the passive car's). The LQR is solved in discrete time at dt_design (the cost
integrated over each step, first order), by the structure-preserving doubling algorithm for the
discrete algebraic Riccati equation (Chu, Fan, Lin, Wang, "Structure-preserving algorithms for
periodic discrete-time algebraic Riccati equations", 2004; for a DARE:

    A_{k+1} = A_k (I + G_k H_k)^-1 A_k,  G_{k+1} = G_k + A_k (I + G_k H_k)^-1 G_k A_k^T,
    H_{k+1} = H_k + A_k^T H_k (I + G_k H_k)^-1 A_k,   A_0 = Phi, G_0 = Gam R^-1 Gam^T, H_0 = Q  (L3)

H_k -> P), K = (R + Gam^T P Gam)^-1 Gam^T P Phi, with Phi = e^(A dt) and Gam its input integral
(scaling and squaring of a Taylor series).

The design the controller uses is this LQR on the model of the co-simulation's exchange,
:func:`delayed_model` (L5): the actuator continues its reference linearly from the last
communication point, the car feels the actuator's force one step later (a ramp through its last
two samples), the Wk filter runs on the seat acceleration held over the step; 36 states (the road
leak, the car, F_a,k, F_a,k-1, u_k-1, x_w), the cost (L2) on them to first order in the step.
:func:`design_matrices` (the continuous model above, without the exchange) is kept as the
reference of the earlier design, which is unstable in the master's loop at 50 km/h.

The implemented law (C7) feeds back what a car measures: the gains on the absolute positions
[q, z_r] are projected (least squares, K_pos Tm^T (Tm Tm^T)^-1) onto the travels s_i and the
tyre deflections d_i = z_u,i - z_r,i (d_i = -F_tyre_dyn,i / k_t); the velocities are the body's
v_z, theta', phi' (inertial) and the wheels' z_u,i' = v_b,i - s_i'; F is the controller's own
copy of (L1) driven by its bounded references, x_w the Wk filter of the seat accelerometer:

    F_ref,i - F_nom = -(K_s s + K_d d + K_v (v_z, theta', phi') + K_w z_u' + K_F F_m
                        + K_P F_m,prev + K_u u_prev + K_x x_w)_i                              (L4)

(F_m, F_m,prev: the controller's copy of F_a,k and F_a,k-1; u_prev its last reference).

What the projection drops (rigid motions of body and road together, which only the tilted
weight feels) is returned as the relative residual.
"""

from __future__ import annotations

import math

from .comfort import analog_sections
from .full_car import FullCarParameters, state_matrices
from .roadgen import N_BAND

#: the signals of a gain row of (L4)
N_SIG = 33


def _zeros(n, m):
    return [[0.0] * m for _ in range(n)]


def _eye(n, s=1.0):
    return [[s if i == j else 0.0 for j in range(n)] for i in range(n)]


def _mul(A, B):
    Bt = list(zip(*B))
    return [[sum(a * b for a, b in zip(row, col)) for col in Bt] for row in A]


def _add(A, B, s=1.0):
    return [[a + s * b for a, b in zip(ra, rb)] for ra, rb in zip(A, B)]


def _T(A):
    return [list(r) for r in zip(*A)]


def _scale(A, s):
    return [[s * a for a in r] for r in A]


def _solve(M, R):
    """X with M X = R (Gauss-Jordan, partial pivoting)."""
    n = len(M)
    a = [list(M[i]) + list(R[i]) for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(a[r][c]))
        if a[piv][c] == 0.0:
            raise ZeroDivisionError("singular matrix in the ride design")
        a[c], a[piv] = a[piv], a[c]
        inv = 1.0 / a[c][c]
        rc = [v * inv for v in a[c]]
        a[c] = rc
        for r in range(n):
            if r != c:
                f = a[r][c]
                if f:
                    a[r] = [x - f * y for x, y in zip(a[r], rc)]
    return [row[n:] for row in a]


def _norm1(A):
    return max(sum(abs(A[i][j]) for i in range(len(A))) for j in range(len(A[0])))


def expm_with_input(A, B, h):
    """(Phi, Gam) = (e^(A h), int_0^h e^(A s) ds B): scaling and squaring of the Taylor series of the
    augmented matrix [[A, B], [0, 0]] (exact to rounding for the orders used)."""
    n, m = len(A), len(B[0])
    M = _zeros(n + m, n + m)
    for i in range(n):
        M[i][:n] = [h * v for v in A[i]]
        M[i][n:] = [h * v for v in B[i]]
    nrm = _norm1(M)
    s = max(0, int(math.ceil(math.log2(nrm / 0.25))) if nrm > 0.25 else 0)
    Ms = _scale(M, 2.0 ** -s)
    E = _eye(n + m)
    term = _eye(n + m)
    for k in range(1, 14):
        term = _scale(_mul(term, Ms), 1.0 / k)
        E = _add(E, term)
    for _ in range(s):
        E = _mul(E, E)
    return [r[:n] for r in E[:n]], [r[n:] for r in E[:n]]


def wk_state_space():
    """(A_w, B_w, C_w) of Wk without its 100 Hz low pass: the cascade of (W1), (W3), (W4), each
    (b2 p^2 + b1 p + b0) / (p^2 + a1 p + a0) in controllable canonical form (x1'' + a1 x1' + a0 x1 = u,
    y = (b0 - b2 a0) x1 + (b1 - b2 a1) x1' + b2 u); the whole has no feed-through."""
    secs = [s for k, s in enumerate(analog_sections("Wk")) if k != 1]
    A, B, C, D = [], [], [], 1.0
    for (b2, b1, b0), (a2, a1, a0), _ in secs:
        b2, b1, b0, a1, a0 = b2 / a2, b1 / a2, b0 / a2, a1 / a2, a0 / a2
        n = len(A)
        A = [row + [0.0, 0.0] for row in A]
        # the new section's input is the cascade's output so far: C x + D u
        A.append([0.0] * n + [0.0, 1.0])
        A.append([c for c in C] + [-a0, -a1])
        B = B + [0.0, D]
        C = [b2 * c for c in C] + [b0 - b2 * a0, b1 - b2 * a1]
        D = b2 * D
    if abs(D) > 1e-12:
        raise AssertionError("Wk without its low pass has a feed-through")
    return A, B, C


def ride_weights(p: FullCarParameters, n: int, at_w: int, Cw, w_s: float, w_t: float, scale: float,
                 r_s_rear: float = 1.0):
    """The state weight Q (n x n) of the cost (L2): the Wk-filtered seat acceleration (its filter state
    from index ``at_w``, a_0 = 1 m/s2), each corner's travel (0.01 m) and dynamic tyre load (m_l g) with
    the weights w_s (the rear corners' travel: w_s r_s_rear) and w_t; every term times ``scale`` (1
    for the continuous cost, h for a step's)."""
    F0 = p.m_l * p.g
    Q = _zeros(n, n)

    def add_outer(row, wgt):
        w = wgt * scale
        for i, a in enumerate(row):
            if a:
                for j, b in enumerate(row):
                    if b:
                        Q[i][j] += w * a * b

    add_outer([0.0] * at_w + list(Cw), 1.0)
    for i, (x, y) in enumerate(p.corners):
        s = [0.0] * n
        s[:3] = [1.0, -x, y]
        s[3 + i] = -1.0
        add_outer(s, (w_s if i < 2 else w_s * r_s_rear) / 0.01 ** 2)
        t = [0.0] * n
        t[3 + i], t[14 + i] = -p.k_t, p.k_t
        add_outer(t, w_t / F0 ** 2)
    return Q


def design_matrices(p: FullCarParameters, f_act: float, rho: float, w_s: float, w_t: float,
                    speed: float = 80.0 / 3.6, r_s_rear: float = 1.0):
    """(A, B, Q, R) of (L1)-(L2): x' = A x + B u, u = (F_ref - F_nom) / F_0 (4)."""
    Ac, Bc = state_matrices(p)  # 14 x 14, 14 x 14 (u = [dF x4, z_r x4, z_r' x4, a_x, a_y])
    N = 28
    F0 = p.m_l * p.g
    A = _zeros(N, N)
    B = _zeros(N, 4)
    for r in range(14):
        A[r][:14] = list(Ac[r])
        for i in range(4):
            A[r][14 + i] = Bc[r][4 + i]  # z_r
            A[r][18 + i] = Bc[r][i]  # F (the actuator force deviation)
    eps = 2.0 * math.pi * N_BAND[0] * speed
    wa = 2.0 * math.pi * f_act
    for i in range(4):
        A[14 + i][14 + i] = -eps
        A[18 + i][18 + i] = -wa
        B[18 + i][i] = wa * F0
    seat = [1.0, -p.x_seat, p.y_seat, 0.0, 0.0, 0.0, 0.0]
    a_row = [sum(seat[k] * A[7 + k][c] for k in range(7)) for c in range(N)]  # a_seat = a_row x
    Aw, Bw, Cw = wk_state_space()
    for r in range(6):
        A[22 + r] = [v + Bw[r] * a for v, a in zip(A[22 + r], a_row)]
        for c in range(6):
            A[22 + r][22 + c] += Aw[r][c]
    Q = ride_weights(p, N, 22, Cw, w_s, w_t, 1.0, r_s_rear)
    R = _eye(4, rho)
    return A, B, Q, R


#: the discrete design state X of (L5): car (14), road (4), F_a,k (4), F_a,k-1 (4), u_k-1 (4), x_w (6)
N_X = 36


def delayed_model(p: FullCarParameters, f_act: float, h: float, speed: float = 80.0 / 3.6):
    """(Phi, Gam): the design model of the co-simulation's exchange (L5), X_{k+1} = Phi X_k + Gam u_k.

    The master exchanges values at the communication points t_k = k h (Gauss-Seidel,
    :mod:`vga_fmu.cosim.algorithm`): the controller's F_ref,k is computed from the car's state at
    t_k; the actuator continues it linearly from F_ref,k-1 over [t_k, t_k+1] ((E1),
    :mod:`vga_fmu.coupling`) through its force loop (L1); the car reads the actuator's force
    F_a,k (a state: no feed-through) and continues it linearly from F_a,k-1 over the same step. So
    the force the car feels over a step is a ramp through the last two samples of the actuator's
    force, one step behind the reference that made it:

        F_car(t_k + s) = F_a,k + (F_a,k - F_a,k-1) s / h,
        F_ref(t_k + s) = F_ref,k + (F_ref,k - F_ref,k-1) s / h,   0 <= s < h            (L5)

    and the controller's Wk filter runs on the seat acceleration at t_k held over the step (C8).
    Discrete state X = [q, q', z_r, F_a,k, F_a,k-1, u_k-1, x_w] (36), u = (F_ref - F_nom) / F_0; the
    car, the road and the force loop exact over the step (the exponential of the continuous part with
    the ramps as states), the Wk filter exact for its held input."""
    Ac, Bc = state_matrices(p)
    F0 = p.m_l * p.g
    nz = 38  # z = [x_c (14), z_r (4), F_a (4), F_car (4), dF_car (4), F_r (4), dF_r (4)]
    Az = _zeros(nz, nz)
    for r in range(14):
        Az[r][:14] = list(Ac[r])
        for i in range(4):
            Az[r][14 + i] = Bc[r][4 + i]
            Az[r][22 + i] = Bc[r][i]
    eps = 2.0 * math.pi * N_BAND[0] * speed
    wa = 2.0 * math.pi * f_act
    for i in range(4):
        Az[14 + i][14 + i] = -eps
        Az[18 + i][18 + i] = -wa
        Az[18 + i][30 + i] = wa
        Az[22 + i][26 + i] = 1.0
        Az[30 + i][34 + i] = 1.0
    E, _ = expm_with_input(Az, _zeros(nz, 1), h)
    # z at t_k from X and u: S X + T u
    S = _zeros(nz, N_X)
    T = _zeros(nz, 4)
    for r in range(22):
        S[r][r] = 1.0
    for i in range(4):
        S[22 + i][18 + i] = 1.0
        S[26 + i][18 + i], S[26 + i][22 + i] = 1.0 / h, -1.0 / h
        T[30 + i][i] = F0
        T[34 + i][i], S[34 + i][26 + i] = F0 / h, -F0 / h
    ES, ET = _mul(E, S), _mul(E, T)
    Phi = _zeros(N_X, N_X)
    Gam = _zeros(N_X, 4)
    for r in range(22):
        Phi[r], Gam[r] = ES[r], ET[r]
    for i in range(4):
        Phi[22 + i][18 + i] = 1.0
        Gam[26 + i][i] = 1.0
    seat = [1.0, -p.x_seat, p.y_seat, 0.0, 0.0, 0.0, 0.0]
    a_row = [0.0] * N_X  # a_seat at t_k: the car's state and the force it reads, F_a,k
    for k in range(7):
        for c in range(14):
            a_row[c] += seat[k] * Ac[7 + k][c]
        for i in range(4):
            a_row[18 + i] += seat[k] * Bc[7 + k][i]
    Pw, Gw = wk_step(h)
    for r in range(6):
        Phi[30 + r] = [Gw[r] * a for a in a_row]
        for c in range(6):
            Phi[30 + r][30 + c] += Pw[r][c]
    return Phi, Gam


_WK_STEPS: dict = {}


def wk_step(h: float):
    """(Phi_w, Gam_w) of :func:`wk_state_space` over h for a held input (exact), cached."""
    if h not in _WK_STEPS:
        Aw, Bw, _ = wk_state_space()
        Pw, Gw = expm_with_input(Aw, [[b] for b in Bw], h)
        _WK_STEPS[h] = (Pw, [g[0] for g in Gw])
    return _WK_STEPS[h]


def delayed_cost(p: FullCarParameters, rho: float, w_s: float, w_t: float, h: float, r_s_rear: float = 1.0):
    """(Q_d, R_d) of (L2) on the state of (L5), the cost integrated over a step to first order."""
    _, _, Cw = wk_state_space()
    return ride_weights(p, N_X, 30, Cw, w_s, w_t, h, r_s_rear), _eye(4, rho * h)


def dare_sda(Phi, Gam, Q, R, tol: float = 1e-11, max_iter: int = 60):
    """P of the DARE P = Phi^T P Phi - Phi^T P Gam (R + Gam^T P Gam)^-1 Gam^T P Phi + Q by (L3)."""
    n = len(Phi)
    Ak = [list(r) for r in Phi]
    Gk = _mul(Gam, _solve(R, _T(Gam)))
    Hk = [list(r) for r in Q]
    I = _eye(n)
    for _ in range(max_iter):
        W = _add(I, _mul(Gk, Hk))
        WiA = _solve(W, Ak)  # (I + G H)^-1 A
        WiG = _solve(W, Gk)  # (I + G H)^-1 G
        At = _T(Ak)
        A1 = _mul(Ak, WiA)
        G1 = _add(Gk, _mul(_mul(Ak, WiG), At))
        H1 = _add(Hk, _mul(_mul(At, Hk), WiA))
        dH = _norm1(_add(H1, Hk, -1.0))
        Ak, Gk, Hk = A1, G1, H1
        if dH <= tol * _norm1(Hk):
            break
    else:
        raise ArithmeticError("the ride design's Riccati iteration did not converge")
    return [[0.5 * (Hk[i][j] + Hk[j][i]) for j in range(n)] for i in range(n)]


def lqr(p: FullCarParameters | None = None, f_act: float = 200.0, rho: float = 0.01, w_s: float = 0.3,
        w_t: float = 0.3, speed: float = 80.0 / 3.6, dt_design: float = 1e-3, r_s_rear: float = 1.0):
    """The gains of (L4) designed on (L5) at the communication step dt_design (the rear travels'
    weight w_s r_s_rear), rows FL, FR, RL, RR,
    columns s (4), d (4), v_z, theta', phi', z_u' (4), F_m (4), F_m,prev (4), u_prev (4, N: the
    last step's F_ref - F_nom), x_w (6) [N per unit], and the projection's relative residual."""
    p = p if p is not None else FullCarParameters()
    for name, v in (("f_act", f_act), ("rho", rho), ("dt_design", dt_design)):
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"ride design: {name} = {v!r} must be positive and finite")
    for name, v in (("w_s", w_s), ("w_t", w_t), ("r_s_rear", r_s_rear)):
        if not (math.isfinite(v) and v >= 0.0):
            raise ValueError(f"ride design: {name} = {v!r} must be finite and >= 0")
    Phi, Gam = delayed_model(p, f_act, dt_design, speed)
    Qd, Rd = delayed_cost(p, rho, w_s, w_t, dt_design, r_s_rear)
    P = dare_sda(Phi, Gam, Qd, Rd)
    GtP = _mul(_T(Gam), P)
    K = _solve(_add(Rd, _mul(GtP, Gam)), _mul(GtP, Phi))  # u = -K X, u in units of F_0
    F0 = p.m_l * p.g
    K = _scale(K, F0)
    return project_gains(p, K)


def project_gains(p: FullCarParameters, K):
    """(L4) from the state gains K [4 x 36] of (L5) (u in N): the positions [q, z_r] projected onto the
    measured travels and tyre deflections (least squares); the gains and the relative residual."""
    F0 = p.m_l * p.g
    Tm = _zeros(8, 11)
    for i, (x, y) in enumerate(p.corners):
        Tm[i][:3] = [1.0, -x, y]
        Tm[i][3 + i] = -1.0
        Tm[4 + i][3 + i] = 1.0
        Tm[4 + i][7 + i] = -1.0
    Kpos = [list(row[:7]) + list(row[14:18]) for row in K]
    TTt = _mul(Tm, _T(Tm))
    Krel = _T(_solve(TTt, _T(_mul(Kpos, _T(Tm)))))
    back = _mul(Krel, Tm)
    num = sum((a - b) ** 2 for ra, rb in zip(Kpos, back) for a, b in zip(ra, rb))
    den = sum(a * a for r in Kpos for a in r)
    gains = [list(Krel[i]) + list(K[i][7:14]) + list(K[i][18:26]) + [k / F0 for k in K[i][26:30]]
             + list(K[i][30:36]) for i in range(4)]
    return gains, math.sqrt(num / den) if den > 0 else 0.0
