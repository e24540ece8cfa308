"""The model-based ride control's host side (numpy): the linear model that predicts any linear law of
the full car on the scenarios' road, the choice of the LQR's weights, and the figures
(docs/ride-control.md). The LQR itself, (L1)-(L4), is :mod:`vga_fmu.vehicle.ride_lqr` (standard
library: the FullCarController FMU designs it at initialisation).

Prediction of a continuous law (:class:`Predictor`; :func:`predict` with ``extra``): the closed loop
of the car ((F1)-(F10), the matrices of :func:`~vga_fmu.vehicle.full_car.second_order_matrices`),
the actuators' force loops as first-order lags of bandwidth f_act, and a :class:`Law` in state
space (the skyhook law (C1)-(C6), :func:`skyhook_law`). Prediction of the model-based law (gains of
(L4); :class:`DelayedPredictor`, :func:`predict` with K): the loop as the co-simulation master runs
it, (D5), sampled at the communication step, the force one step behind the reference. Both driven
by the scenarios' road: independent left and right ISO 8608 tracks (Gd(n) = Gd(n0) (n / n0)^-2 over
n_min .. n_max), each rear wheel on its front track delayed by L / V:

    ms(y) = sum over sides of int |H_y,front(f) + H_y,rear(f) e^(-j 2 pi f L / V)|^2 Gd(f / V) / V df   (D4)

on a log grid of frequencies (the seat acceleration weighted by Wk, ISO 2631-1,
:func:`vga_fmu.vehicle.comfort.response`).

Weights (:func:`design`, :func:`design_weights`): for an actuator bandwidth f_act, a force weight
rho and a design speed, the smallest tyre-load weight w_t (for each ratio w_s / w_t of
:data:`WEIGHT_RATIOS` and each share r_s,rear of the rear travels of :data:`REAR_RATIOS`) for which (D4) on (D5) keeps every corner's travel and dynamic tyre-load RMS
at most beta times the passive car's; of those the one with the least seat Wk RMS. The search uses
the numpy twin of the controller's design (:func:`gains_delayed`, equal to it to rounding).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import ride_lqr
from .comfort import response as wk_response
from .full_car import FullCarParameters, second_order_matrices
from .roadgen import GD_N0, N0, N_BAND

#: the design speeds [km/h] (the map's)
DESIGN_SPEEDS_KMH = (50.0, 80.0, 120.0)


def wk_state_space():
    """(A_w, B_w, C_w) of :func:`vga_fmu.vehicle.ride_lqr.wk_state_space` as arrays."""
    A, B, C = ride_lqr.wk_state_space()
    return np.array(A), np.array(B), np.array(C)


def care(A, B, Q, R):
    """P of A^T P + P A - P B R^-1 B^T P + Q = 0 (stabilising), from the Hamiltonian's stable
    invariant subspace (eigenvectors); returns (P, K = R^-1 B^T P)."""
    n = A.shape[0]
    Ri = np.linalg.inv(R)
    H = np.block([[A, -B @ Ri @ B.T], [-Q, -A.T]])
    ev, V = np.linalg.eig(H)
    idx = np.argsort(ev.real)[:n]
    if not np.all(ev.real[idx] < 0.0):
        raise ValueError("Riccati equation: the Hamiltonian has no n-dimensional stable subspace")
    X1, X2 = V[:n, idx], V[n:, idx]
    P = np.real(X2 @ np.linalg.inv(X1))
    P = 0.5 * (P + P.T)
    return P, Ri @ B.T @ P


class CarModel:
    """The linear car's matrices and measurement maps (numpy) for the design and the predictions."""

    def __init__(self, p: FullCarParameters | None = None):
        self.p = p = p if p is not None else FullCarParameters()
        M, K, C, Bq = (np.array(a, dtype=float) for a in second_order_matrices(p))
        self.Mi = np.diag(1.0 / M)
        self.K, self.C, self.Bq = K, C, Bq
        E = np.zeros((4, 7))
        for i, (x, y) in enumerate(p.corners):
            E[i, :3] = (1.0, -x, y)
            E[i, 3 + i] = -1.0
        self.E = E  # s = E q
        self.Eb = E.copy()
        self.Eb[:, 3:] = 0.0  # body point above wheel i
        self.seat = np.array([1.0, -p.x_seat, p.y_seat, 0.0, 0.0, 0.0, 0.0])
        # car: x_c = [q, q'], x_c' = A x_c + B_F F + B_r z_r + B_rd z_r'
        A = np.zeros((14, 14))
        A[:7, 7:] = np.eye(7)
        A[7:, :7] = -self.Mi @ K
        A[7:, 7:] = -self.Mi @ C
        self.A = A
        self.B_F = np.vstack([np.zeros((7, 4)), self.Mi @ Bq[:, 0:4]])
        self.B_r = np.vstack([np.zeros((7, 4)), self.Mi @ Bq[:, 4:8]])
        self.B_rd = np.vstack([np.zeros((7, 4)), self.Mi @ Bq[:, 8:12]])

    def measurement(self):
        """(Y_x, Y_r, Y_rd): the measured signals y = [s, d, v_z, theta', phi', z_u'] (15) of (L4)
        as y = Y_x x_c + Y_r z_r (+ Y_rd z_r' = 0)."""
        Yx = np.zeros((15, 14))
        Yr = np.zeros((15, 4))
        Yx[0:4, :7] = self.E
        for i in range(4):
            Yx[4 + i, 3 + i] = 1.0
            Yr[4 + i, i] = -1.0
        Yx[8:11, 7:10] = np.eye(3)
        Yx[11:15, 10:14] = np.eye(4)
        return Yx, Yr

    def seat_row(self):
        """(a_x, a_F, a_r): a_seat = a_x x_c + a_F F + a_r z_r, (F11)."""
        rows = slice(7, 14)
        return (self.seat @ self.A[rows], self.seat @ self.B_F[rows], self.seat @ self.B_r[rows])


@dataclass
class Law:
    """A linear law in state space: controller state x_k, x_k' = A x_k + B_y y + B_a a_seat + B_F F_ref,
    F_ref - F_nom = C x_k + D y (y of :meth:`CarModel.measurement`)."""

    A: np.ndarray
    B_y: np.ndarray
    B_a: np.ndarray
    B_F: np.ndarray
    C: np.ndarray
    D: np.ndarray


def closed_loop(car: CarModel, law: Law | None, f_act: float):
    """(A_cl, B_cl, out): the car with its actuators' lags (D1) under ``law`` (None: passive), road
    heights z_r (4) in; ``out`` maps the state and z_r to the outputs a_seat, s, F_tyre, F_act - F_nom."""
    Yx, Yr = car.measurement()
    ax, aF, ar = car.seat_row()
    wa = 2.0 * math.pi * f_act
    if law is None:
        A, B = car.A, car.B_r
        n = 14
        out = {"a_seat": (ax[None], ar[None]), "travel": (np.hstack([car.E, np.zeros((4, 7))]), np.zeros((4, 4))),
               "F": (np.zeros((4, 14)), np.zeros((4, 4)))}
    else:
        nk = law.A.shape[0]
        n = 14 + 4 + nk
        A = np.zeros((n, n))
        B = np.zeros((n, 4))
        A[:14, :14] = car.A
        A[:14, 14:18] = car.B_F
        B[:14] = car.B_r
        # F_ref = C x_k + D (Yx x_c + Yr z_r)
        Fx = np.zeros((4, n))
        Fx[:, :14] = law.D @ Yx
        Fx[:, 18:] = law.C
        Fr = law.D @ Yr
        A[14:18] = wa * Fx
        A[14:18, 14:18] -= wa * np.eye(4)
        B[14:18] = wa * Fr
        # a_seat = ax x_c + aF F + ar z_r
        a_row = np.zeros(n)
        a_row[:14] = ax
        a_row[14:18] = aF
        A[18:] += law.A @ np.eye(nk, n, 18)
        A[18:, :14] += law.B_y @ Yx
        A[18:] += np.outer(law.B_a, a_row)
        A[18:] += law.B_F @ Fx
        B[18:] = law.B_y @ Yr + np.outer(law.B_a, ar) + law.B_F @ Fr
        out = {"a_seat": (a_row[None], ar[None]), "travel": (np.hstack([car.E, np.zeros((4, n - 7))]), np.zeros((4, 4))),
               "F": (np.eye(4, n, 14), np.zeros((4, 4)))}
    # dynamic tyre load k_t (z_r - z_u) (c_t = 0 in the design model's outputs; c_t z_r' adds for c_t > 0)
    Ft = np.zeros((4, n))
    for i in range(4):
        Ft[i, 3 + i] = -car.p.k_t
    out["F_tyre"] = (Ft, car.p.k_t * np.eye(4))
    return A, B, out


class Predictor:
    """(D4) for a closed loop on a log grid of frequencies: responses and mean squares."""

    def __init__(self, car: CarModel, law: Law | None, f_act: float, n_freq: int = 400,
                 f_range=(0.05, 150.0)):
        self.car = car
        self.f = np.geomspace(f_range[0], f_range[1], n_freq)
        self.w = 2.0 * math.pi * self.f
        A, B, out = closed_loop(car, law, f_act)
        self.A = A
        n = A.shape[0]
        X = np.linalg.solve(1j * self.w[:, None, None] * np.eye(n)[None] - A[None],
                            np.broadcast_to(B.astype(complex), (len(self.w), n, 4)))
        self.H = {k: Cx[None] @ X + Dr[None] for k, (Cx, Dr) in out.items()}
        self.H["a_seat_wk"] = self.H["a_seat"] * wk_response(self.f)[:, None, None]

    def stable(self) -> bool:
        return bool(np.max(np.linalg.eigvals(self.A).real) < 0.0)

    def road_psd(self, speed: float, Gd_n0: float, band=N_BAND) -> np.ndarray:
        n = self.f / speed
        return np.where((n >= band[0]) & (n <= band[1]), Gd_n0 * (n / N0) ** -2.0 / speed, 0.0)

    def mean_squares(self, speed: float, Gd_n0: float = GD_N0["C"]) -> dict:
        """Mean squares (D4) of every output row (a_seat, a_seat_wk: one; travel, F_tyre, F: per corner)."""
        G = self.road_psd(speed, Gd_n0)
        d = np.exp(-1j * self.w * self.car.p.wheelbase / speed)
        res = {}
        for k, H in self.H.items():
            tot = 0.0
            for fr, rr in ((0, 2), (1, 3)):  # left track: FL, then RL delayed; right: FR, RR
                h = H[:, :, fr] + H[:, :, rr] * d[:, None]
                tot = tot + np.trapezoid(np.abs(h) ** 2 * G[:, None], self.f, axis=0)
            res[k] = tot
        return res


def gains_continuous(p: FullCarParameters, f_act: float, rho: float, w_s: float, w_t: float,
                     speed: float = 80.0 / 3.6) -> np.ndarray:
    """The continuous-time LQR of (L1)-(L2) without the exchange's delay (numpy: Hamiltonian
    eigenvectors, :func:`care`) projected as (L4) on the 25 signals without F_m,prev and u_prev: what
    the design was before it took the co-simulation's exchange (L5) into account (it limit-cycles at
    50 km/h in the co-simulation, docs/ride-control.md)."""
    A, B, Q, R = (np.array(m, dtype=float) for m in ride_lqr.design_matrices(p, f_act, rho, w_s, w_t, speed))
    _, K = care(A, B, Q, R)
    K = K * p.m_l * p.g
    car = CarModel(p)
    Kpos = np.hstack([K[:, :7], K[:, 14:18]])
    Tm = np.zeros((8, 11))
    Tm[0:4, :7] = car.E
    for i in range(4):
        Tm[4 + i, 3 + i] = 1.0
        Tm[4 + i, 7 + i] = -1.0
    return np.hstack([Kpos @ np.linalg.pinv(Tm), K[:, 7:14], K[:, 18:22], K[:, 22:28]])


def expm(M: np.ndarray) -> np.ndarray:
    """e^M by scaling and squaring of the Taylor series (numpy; an independent twin of
    :func:`vga_fmu.vehicle.ride_lqr.expm_with_input`)."""
    nrm = np.max(np.sum(np.abs(M), axis=0))
    s = max(0, int(math.ceil(math.log2(nrm / 0.25)))) if nrm > 0.25 else 0
    Ms = M / 2.0 ** s
    E = np.eye(M.shape[0])
    term = np.eye(M.shape[0])
    for k in range(1, 16):
        term = term @ Ms / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def dare(Phi, Gam, Q, R, tol: float = 1e-12, max_iter: int = 80) -> np.ndarray:
    """P of the DARE by the structure-preserving doubling algorithm (L3) (numpy)."""
    n = Phi.shape[0]
    A, G, H = Phi.copy(), Gam @ np.linalg.solve(R, Gam.T), Q.copy()
    I = np.eye(n)
    for _ in range(max_iter):
        W = I + G @ H
        WiA, WiG = np.linalg.solve(W, A), np.linalg.solve(W, G)
        H1 = H + A.T @ H @ WiA
        G, A = G + A @ WiG @ A.T, A @ WiA
        done = np.max(np.sum(np.abs(H1 - H), axis=0)) <= tol * np.max(np.sum(np.abs(H1), axis=0))
        H = H1
        if done:
            return 0.5 * (H + H.T)
    raise ArithmeticError("Riccati doubling did not converge")


_MODELS: dict = {}


def gains_delayed(p: FullCarParameters, f_act: float, rho: float, w_s: float, w_t: float,
                  speed: float = 80.0 / 3.6, h: float = 1e-3, r_s_rear: float = 1.0) -> np.ndarray:
    """The discrete LQR on the exchange's model (L5) (numpy DARE on the stdlib model of
    :func:`vga_fmu.vehicle.ride_lqr.delayed_model`), projected as (L4): 4 x 33 gains, the same as
    :func:`vga_fmu.vehicle.ride_lqr.lqr` (what the controller computes) to rounding; the weight
    search's fast stand-in."""
    key = (p, float(f_act), float(speed), float(h))
    if key not in _MODELS:
        if len(_MODELS) > 32:
            _MODELS.clear()
        _MODELS[key] = tuple(np.array(m) for m in ride_lqr.delayed_model(p, f_act, h, speed))
    Phi, Gam = _MODELS[key]
    Q, R = (np.array(m) for m in ride_lqr.delayed_cost(p, rho, w_s, w_t, h, r_s_rear))
    P = dare(Phi, Gam, Q, R)
    K = np.linalg.solve(R + Gam.T @ P @ Gam, Gam.T @ P @ Phi) * (p.m_l * p.g)
    return np.array(ride_lqr.project_gains(p, K.tolist())[0])


class DelayedPredictor:
    """The co-simulation's loop as the master runs it, (L5), closed under the gains K (4 x 33, None:
    the passive car) with the road samples as inputs, built independently of the design (numpy):

        X_k+1 = A_cl X_k + B_cl r_k,  X = [q, q', F_a,k, F_a,k-1, u_k-1, x_w, r_k-1]      (D5)

    the car, its road input continued linearly from r_k-1 to r_k, and the force loop exact over the
    step; outputs at the communication points (what the recorder sees). Responses on a grid up to
    the Nyquist frequency, z = e^(j omega h); mean squares as (D4) over the sampled road's PSD."""

    def __init__(self, car: CarModel, K, f_act: float, h: float = 1e-3, n_freq: int = 600,
                 f_range=(0.05, None)):
        self.car, self.h = car, h
        p = car.p
        wa = 2.0 * math.pi * f_act
        Aw, Bw, Cw = wk_state_space()
        # continuous part over a step: z = [x_c, F_a, F_car, dF_car, F_r, dF_r, Z_r, dZ_r] (42)
        Az = np.zeros((42, 42))
        Az[:14, :14] = car.A
        Az[:14, 18:22] = car.B_F
        Az[:14, 34:38] = car.B_r
        Az[:14, 38:42] = car.B_rd
        Az[14:18, 14:18] = -wa * np.eye(4)
        Az[14:18, 26:30] = wa * np.eye(4)
        Az[18:22, 22:26] = np.eye(4)
        Az[26:30, 30:34] = np.eye(4)
        Az[34:38, 38:42] = np.eye(4)
        E = expm(Az * h)
        n, I4 = 36, np.eye(4)
        # y = My X + Mr r (the 33 signals of (L4))
        Yx, Yr = car.measurement()
        My, Mr = np.zeros((33, n)), np.zeros((33, 4))
        My[:15, :14], Mr[:15] = Yx, Yr
        My[15:27, 14:26] = np.eye(12)
        My[27:33, 26:32] = np.eye(6)
        Kd = np.zeros((4, 33)) if K is None else np.asarray(K, dtype=float)
        Ku, Kr = -Kd @ My, -Kd @ Mr  # u = Ku X + Kr r [N]
        Sx, Sr = np.zeros((42, n)), np.zeros((42, 4))
        Sx[:18, :18] = np.eye(18)
        Sx[18:22, 14:18] = I4
        Sx[22:26, 14:18], Sx[22:26, 18:22] = I4 / h, -I4 / h
        Sx[26:30], Sr[26:30] = Ku, Kr
        Sx[30:34], Sr[30:34] = Ku / h, Kr / h
        Sx[30:34, 22:26] -= I4 / h
        Sr[34:38] = I4
        Sr[38:42], Sx[38:42, 32:36] = I4 / h, -I4 / h
        ax, aF, _ = car.seat_row()
        a_row = np.zeros(n)
        a_row[:14], a_row[14:18] = ax, aF
        Pw = expm(np.block([[Aw, Bw[:, None]], [np.zeros((1, 7))]]) * h)
        A, B = np.zeros((n, n)), np.zeros((n, 4))
        A[:18], B[:18] = E[:18] @ Sx, E[:18] @ Sr
        A[18:22, 14:18] = I4
        A[22:26], B[22:26] = Ku, Kr
        A[26:32, 26:32] = Pw[:6, :6]
        A[26:32] += np.outer(Pw[:6, 6], a_row)
        B[32:36] = I4
        self.A, self.B = A, B
        Ft = np.zeros((4, n))
        Ft[:, 3:7] = -p.k_t * I4
        self.out = {"a_seat": (a_row[None], np.zeros((1, 4))),
                    "travel": (np.hstack([car.E, np.zeros((4, n - 7))]), np.zeros((4, 4))),
                    "F_tyre": (Ft, p.k_t * I4), "F": (np.eye(4, n, 14), np.zeros((4, 4))),
                    "F_ref": (Ku, Kr)}
        f_hi = f_range[1] if f_range[1] is not None else 0.499 / h
        self.f = np.geomspace(f_range[0], f_hi, n_freq)
        self.w = 2.0 * math.pi * self.f
        zz = np.exp(1j * self.w * h)
        X = np.linalg.solve(zz[:, None, None] * np.eye(n)[None] - A[None],
                            np.broadcast_to(B.astype(complex), (len(self.w), n, 4)))
        self.H = {k: Cx[None] @ X + Dr[None] for k, (Cx, Dr) in self.out.items()}
        self.H["a_seat_wk"] = self.H["a_seat"] * wk_response(self.f)[:, None, None]

    def stable(self) -> bool:
        return bool(np.max(np.abs(np.linalg.eigvals(self.A))) < 1.0)

    def spectral_radius(self) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(self.A))))

    road_psd = Predictor.road_psd
    mean_squares = Predictor.mean_squares


@dataclass
class Design:
    """The outcome of :func:`design`: the weights, the gains of (L4) and what the linear model predicts."""

    f_act: float
    rho: float
    speed_kmh: float
    beta: float
    w_s: float
    w_t: float
    r_s_rear: float
    K: np.ndarray
    projection_residual: float
    predicted: dict = field(default_factory=dict)


def predict(p: FullCarParameters, K, f_act: float, speeds_kmh=DESIGN_SPEEDS_KMH, extra: Law | None = None) -> dict:
    """Per speed: RMS ratios to the passive car of the seat Wk, the worst corner's travel and tyre load,
    the worst corner's force RMS [N] and the passive seat Wk RMS [m/s2] on class C (linear model,
    (D4)); ``stable``: the closed loop's eigenvalues. K None: only ``extra`` (e.g. the skyhook law)."""
    car = CarModel(p)
    if K is not None:  # the model-based law: the exchange's loop (D5)
        if extra is not None:
            raise ValueError("predict: the gains of (L4) are predicted on (D5), without an extra law")
        base, act = DelayedPredictor(car, None, f_act), DelayedPredictor(car, K, f_act)
    else:
        base, act = Predictor(car, None, f_act), Predictor(car, extra, f_act)
    out = {"stable": act.stable()}
    for v in speeds_kmh:
        a, b = base.mean_squares(v / 3.6), act.mean_squares(v / 3.6)
        out[v] = {"seat_wk": float(np.sqrt(b["a_seat_wk"][0] / a["a_seat_wk"][0])),
                  "travel": float(np.max(np.sqrt(b["travel"] / a["travel"]))),
                  "tyre": float(np.max(np.sqrt(b["F_tyre"] / a["F_tyre"]))),
                  "force_rms_C": float(np.max(np.sqrt(b["F"]))),
                  "seat_wk_passive_C": float(np.sqrt(a["a_seat_wk"][0]))}
    return out


#: the ratios w_s / w_t that :func:`design` tries
WEIGHT_RATIOS = (0.03, 0.1, 0.3)
#: the rear travels' shares r_s,rear of the travel weight that :func:`design` tries: the travel and
#: tyre-load bounds bind at the front corners (wheel hop under the seat), the rear ones keep slack
#: that an equal weight spends on travel no bound asks for (docs/ride-control.md, section 2)
REAR_RATIOS = (1.0, 0.3, 0.1)


def design(p: FullCarParameters | None = None, f_act: float = 200.0, rho: float = 0.01, speed_kmh: float = 80.0,
           beta: float = 0.95, final: bool = True) -> Design:
    """The weights w_s, w_t, r_s_rear of (L2) for the car p, actuators of force bandwidth f_act [Hz],
    the force weight rho and the design speed [km/h]: for each ratio w_s / w_t of
    :data:`WEIGHT_RATIOS` and each rear share r_s_rear of :data:`REAR_RATIOS`, the smallest w_t (doubling from 0.1, then 10 bisections on log w_t) for which the linear model
    predicts travel and dynamic tyre-load RMS of every corner at most beta times the passive
    car's at the design speed; of those, the one with the least seat Wk RMS. Deterministic.
    ``final``: the gains of the discrete design the controller computes
    (:func:`vga_fmu.vehicle.ride_lqr.lqr`), else the continuous stand-in.
    """
    p = p if p is not None else FullCarParameters()
    V = speed_kmh / 3.6

    def trial(w_s, w_t, r):
        K = gains_delayed(p, f_act, rho, w_s, w_t, V, r_s_rear=r)
        pr = predict(p, K, f_act, (speed_kmh,))
        r = pr[speed_kmh]
        return pr["stable"] and r["travel"] <= beta and r["tyre"] <= beta, r["seat_wk"]

    best = None
    for r, g in itertools.product(REAR_RATIOS, WEIGHT_RATIOS):
        lo, hi = None, 0.1
        while True:
            ok, wk = trial(g * hi, hi, r)
            if ok:
                break
            lo, hi = hi, 2.0 * hi
            if hi > 1e4:
                break
        if not ok:
            continue
        if lo is not None:
            for _ in range(10):
                mid = math.sqrt(lo * hi)
                ok_m, wk_m = trial(g * mid, mid, r)
                if ok_m:
                    hi, wk = mid, wk_m
                else:
                    lo = mid
        if best is None or wk < best[0]:
            best = (wk, g * hi, hi, r)
    if best is None:
        raise ValueError(f"no weights keep travel and tyre load within {beta} of the passive car's")
    _, w_s, w_t, r = best
    if final:
        K, resid = ride_lqr.lqr(p, f_act, rho, w_s, w_t, V, r_s_rear=r)
        K = np.array(K)
    else:
        K, resid = gains_delayed(p, f_act, rho, w_s, w_t, V, r_s_rear=r), float("nan")
    return Design(f_act, rho, speed_kmh, beta, w_s, w_t, r, K, resid, predict(p, K, f_act))


_WEIGHTS: dict = {}


def design_weights(f_act: float, rho: float, speed_kmh: float, beta: float = 0.95) -> tuple[float, float, float]:
    """(w_s, w_t, r_s_rear) of :func:`design` for the default car, w_s and w_t rounded to 4 significant
    digits (what the scenarios and the sweeps' point function set); cached per process."""
    key = (float(f_act), float(rho), float(speed_kmh), float(beta))
    if key not in _WEIGHTS:
        d = design(f_act=f_act, rho=rho, speed_kmh=speed_kmh, beta=beta, final=False)
        _WEIGHTS[key] = (float(f"{d.w_s:.4g}"), float(f"{d.w_t:.4g}"), float(d.r_s_rear))
    return _WEIGHTS[key]


_SKY: dict = {}

#: the VGA's force bandwidth for the skyhook's schedule: the first-order fit of its force loop at
#: 200 N amplitude (docs/ride-control.md, "The VGA's force loop": 19.6 Hz), the forces a skyhook asks
SKYHOOK_F_ACT = 20.0


def skyhook_gain(speed_kmh: float, f_act: float = SKYHOOK_F_ACT, beta: float = 0.998,
                 c_max: float | None = None) -> float:
    """The skyhook gain c_sky [N.s/m] of the modal law (C2)-(C4) for a speed: the largest c_sky up to
    c_max (the parameter's default) for which the linear model (D4) of the law (k_att = 0, force loops
    at f_act) keeps every corner's travel and dynamic tyre-load RMS at most beta times the passive
    car's on the scenarios' road (from c_max down by factors of 0.8 to the first that does, then 10
    bisections; if none does, the gain of that grid with the least worst ratio; 3 significant
    digits; cached). A skyhook on the body velocities loads the tyres at
    wheel hop, the more the slower the car (the wheelbase filter takes the body modes' share of the
    seat Wk): the speed-scheduled gain keeps the car within the passive car's tyre loads. The margin
    1 - beta is small: the model's tyre load is close to the co-simulation's at the gains it picks (50
    km/h, c_sky 1000: 0.998 in both), not at large ones (2500: 1.011 against 1.021)."""
    from ..parameters import default
    from .suspension import FullCarControl

    c_max = float(default("c_sky") if c_max is None else c_max)
    key = (float(speed_kmh), float(f_act), float(beta), c_max)
    if key not in _SKY:
        p = FullCarParameters()
        car = CarModel(p)
        V = speed_kmh / 3.6
        a = Predictor(car, None, f_act).mean_squares(V)

        def worst(c):
            b = Predictor(car, skyhook_law(FullCarControl(p, c_sky=c)), f_act).mean_squares(V)
            return max(np.max(np.sqrt(b["travel"] / a["travel"])), np.max(np.sqrt(b["F_tyre"] / a["F_tyre"])))

        grid = [c_max * 0.8 ** k for k in range(14)]  # down to 5 % of c_max
        hi, lo, seen = None, None, []
        for c in grid:
            r = worst(c)
            seen.append((r, c))
            if r <= beta:
                lo = c
                break
            hi = c
        if lo is None:  # none within beta: the gain of the least tyre load and travel
            lo = min(seen)[1]
        elif hi is not None:
            for _ in range(10):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if worst(mid) <= beta else (lo, mid)
        _SKY[key] = float(f"{lo:.3g}")
    return _SKY[key]


def skyhook_law(ctl) -> Law:
    """The linear part of the law (C1)-(C6) of a :class:`vga_fmu.vehicle.suspension.FullCarControl`
    (its bounds aside) as a :class:`Law` with the states [h_f, F_Iz, M_Iy, M_Ix]: the output matrices by
    evaluating the law on unit inputs and states, the integrals' and the filter's dynamics from (C2)-(C4)."""
    from .suspension import FullCarControl

    if not isinstance(ctl, FullCarControl) or ctl.ride_model:
        raise ValueError("skyhook_law takes a FullCarControl in its skyhook mode")
    F0 = ctl.F_nom
    zero = (0.0,) * 4

    def out(v=(0.0, 0.0, 0.0), s=zero, state=(0.0, 0.0, 0.0, 0.0)):
        saved = ctl.get_state()
        ctl.set_state(list(state) + saved[4:])
        try:
            return np.array(ctl._unbounded(*v, s, 0.0, 0.0)) - F0
        finally:
            ctl.set_state(saved)

    D = np.zeros((4, 15))
    for j in range(4):
        e = [0.0] * 4
        e[j] = 1.0
        D[:, j] = out(s=tuple(e))
    for j in range(3):
        e = [0.0] * 3
        e[j] = 1.0
        D[:, 8 + j] = out(v=tuple(e))
    C = np.zeros((4, 4))
    for j in range(4):
        e = [0.0] * 4
        e[j] = 1.0
        C[:, j] = out(state=tuple(e))
    A = np.zeros((4, 4))
    B_y = np.zeros((4, 15))
    p = ctl.p
    dth = np.array([-1.0, -1.0, 1.0, 1.0]) / (2 * ctl.L)  # (C1)
    dph = np.array([1.0 / p.t_f, -1.0 / p.t_f, 1.0 / p.t_r, -1.0 / p.t_r]) / 2
    if ctl.T_level > 0.0:
        A[0, 0] = -1.0 / ctl.T_level
        B_y[0, :4] = 0.25 / ctl.T_level
        A[1, 0] = ctl.S_z * ctl.ki_level
    else:  # h_f = h_s
        B_y[1, :4] = ctl.S_z * ctl.ki_level * 0.25
    B_y[2, :4] = ctl.S_th * ctl.ki_att * dth
    B_y[3, :4] = ctl.S_ph * ctl.ki_att * dph
    return Law(A, B_y, np.zeros(4), np.zeros((4, 4)), C, D)


def seat_response(p: FullCarParameters, laws: dict, speed_kmh: float = 80.0, n_freq: int = 400) -> dict:
    """The road -> seat transmissibility, Wk-weighted, of each law (name -> (Law or None, f_act); a gain
    matrix of (L4) instead of a Law: on the exchange's loop (D5)):
    sqrt(sum over the two tracks of |H_front + H_rear e^(-j 2 pi f L / V)|^2) [(m/s2)/m] on a log grid
    from 0.3 to 50 Hz (the mean square of (D4) is its square integrated against the track's PSD)."""
    car = CarModel(p)
    res = {}
    f = None
    for name, (law, f_act) in laws.items():
        if isinstance(law, np.ndarray):  # gains of (L4): the exchange's loop (D5)
            pr = DelayedPredictor(car, law, f_act, n_freq=n_freq, f_range=(0.3, 50.0))
        else:
            pr = Predictor(car, law, f_act, n_freq=n_freq, f_range=(0.3, 50.0))
        d = np.exp(-1j * pr.w * p.wheelbase / (speed_kmh / 3.6))
        H = pr.H["a_seat_wk"][:, 0, :]
        res[name] = np.sqrt(sum(np.abs(H[:, fr] + H[:, rr] * d) ** 2 for fr, rr in ((0, 2), (1, 3))))
        f = pr.f
    res["f"] = f
    return res


def write_response_figure(out_dir, vga: tuple = (20.0, 10.0), speed_kmh: float = 80.0) -> Path:
    """``ride_response.csv`` and ``.png`` in out_dir: the Wk-weighted road -> seat transmissibility of
    :func:`seat_response` at speed_kmh for the passive car, the skyhook law with the former attitude
    stiffness (k_att = 20 kN/m) and with the default (k_att = 0), and the model-based law of the EM car
    (defaults) and of the VGA car (vga = (f_act_ride, rho_ride), weights of :func:`design_weights`)."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..parameters import default
    from .suspension import FullCarControl

    p = FullCarParameters()
    V = speed_kmh / 3.6
    em = design_weights(default("f_act_ride"), default("rho_ride"), speed_kmh)
    vw = design_weights(vga[0], vga[1], speed_kmh)
    K_em, _ = ride_lqr.lqr(p, default("f_act_ride"), default("rho_ride"), em[0], em[1], V, r_s_rear=em[2])
    K_vga, _ = ride_lqr.lqr(p, vga[0], vga[1], vw[0], vw[1], V, r_s_rear=vw[2])
    f_em, f_vga = default("f_act_ride"), vga[0]
    laws = {"passive": (None, f_em),
            "skyhook, k_att 20 kN/m (former)": (skyhook_law(FullCarControl(p, k_att=20e3)), f_em),
            "skyhook, k_att 0": (skyhook_law(FullCarControl(p)), f_em),
            f"LQR, EM ({f_em:.0f} Hz)": (np.array(K_em), f_em),
            f"LQR, VGA ({f_vga:.0f} Hz, rho {vga[1]:g})": (np.array(K_vga), f_vga)}
    r = seat_response(p, laws, speed_kmh)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    names = [k for k in laws]
    with open(out_dir / "ride_response.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["f_Hz"] + names)
        for k, f in enumerate(r["f"]):
            w.writerow([f"{f:.5g}"] + [f"{r[n][k]:.5g}" for n in names])
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for n in names:
        ax.loglog(r["f"], r[n], label=n, lw=2.0 if n == "passive" else 1.4)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("Wk-weighted seat acceleration per road height [(m/s2)/m]")
    ax.set_title(f"Road -> seat (Wk), both tracks, rear wheels delayed, {speed_kmh:.0f} km/h (linear model)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "ride_response.png", dpi=110)
    plt.close(fig)
    return out_dir / "ride_response.csv"


def write_frontier_figure(frontier_csv, map_csv, out_dir) -> Path:
    """``full_car_frontier.png`` and ``.csv`` in out_dir from the sweeps' tables: per road (class B and C at
    80 km/h, class C at 50 km/h) the seat Wk RMS against the mean bus power of the EM and VGA cars over
    the force weight rho (model-based law), the map's skyhook VGA car and the passive car as points."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..files import read_csv as read_table  # a sweep table: CSV rows as strings

    fr, mp = read_table(frontier_csv), read_table(map_csv)
    roads = (("B", 80.0), ("C", 80.0), ("C", 50.0))
    out_dir = Path(out_dir)
    rows = []
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for ax, (cls, v) in zip(axes, roads):
        pts = [r for r in fr if r["road.class"] == cls and float(r["road.speed_kmh"]) == v]
        pts.sort(key=lambda r: float(r["em_ctl.rho_ride"]))
        m = [r for r in mp if r["road.class"] == cls and float(r["road.speed_kmh"]) == v]
        for r in pts:
            rows.append({"class": cls, "speed_kmh": v, "car": "EM, LQR", "rho": float(r["em_ctl.rho_ride"]),
                         "seat_wk": float(r["seat_wk_rms_em"]), "bus_power_W": float(r["em_bus_power_mean"])})
            rows.append({"class": cls, "speed_kmh": v, "car": "VGA, LQR", "rho": float(r["ctl.rho_ride"]),
                         "seat_wk": float(r["seat_wk_rms_active"]), "bus_power_W": float(r["vga_bus_power_mean"])})
        if m:
            rows.append({"class": cls, "speed_kmh": v, "car": "VGA, skyhook", "rho": float("nan"),
                         "seat_wk": float(m[0]["seat_wk_rms_active"]), "bus_power_W": float(m[0]["vga_bus_power_mean"])})
            rows.append({"class": cls, "speed_kmh": v, "car": "passive", "rho": float("nan"),
                         "seat_wk": float(m[0]["seat_wk_rms_passive"]), "bus_power_W": 0.0})
        here = [r for r in rows if r["class"] == cls and r["speed_kmh"] == v]
        for car, style in (("EM, LQR", "o-"), ("VGA, LQR", "s-"), ("VGA, skyhook", "D"), ("passive", "k*")):
            c = [r for r in here if r["car"] == car]
            if c:
                ax.plot([r["bus_power_W"] for r in c], [r["seat_wk"] for r in c], style, label=car, ms=8)
                for r in c:
                    if r["rho"] == r["rho"]:
                        ax.annotate(f"{r['rho']:g}", (r["bus_power_W"], r["seat_wk"]), fontsize=7,
                                    textcoords="offset points", xytext=(4, 4))
        ax.set_xscale("symlog", linthresh=10.0)
        ax.set_title(f"class {cls}, {v:.0f} km/h")
        ax.set_xlabel("mean bus power, four actuators [W]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("seat Wk RMS [m/s2]")
    axes[0].legend(fontsize=8)
    fig.suptitle("Comfort against power: the force weight rho of the model-based law (labels), passive as a point")
    fig.tight_layout()
    fig.savefig(out_dir / "full_car_frontier.png", dpi=110)
    plt.close(fig)
    with open(out_dir / "full_car_frontier.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["class", "speed_kmh", "car", "rho", "seat_wk", "bus_power_W"])
        w.writeheader()
        w.writerows(rows)
    return out_dir / "full_car_frontier.csv"


if __name__ == "__main__":  # its command line: vga_fmu.cli.ride_design
    from vga_fmu.cli.ride_design import main

    raise SystemExit(main())
