"""Suspension control of the whole car: modal skyhook, levelling, attitude control and the
load-transfer feed-forward, giving the four actuators' F_ref (docs/full-vehicle.md,
"Suspension control").

Sensors: the body's heave velocity v_z and roll and pitch rates (inertial), the
four suspension travels s_i, and the manoeuvre accelerations a_x, a_y. Modal
travels of the body relative to the wheels (:mod:`vga_fmu.vehicle.full_car`
signs: pitch nose down, roll left side up):

    h_s     = (s_FL + s_FR + s_RL + s_RR) / 4                                   (C1)
    theta_s = ((s_RL + s_RR) - (s_FL + s_FR)) / (2 L)
    phi_s   = ((s_FL - s_FR) / t_f + (s_RL - s_RR) / t_r) / 2

Modal demands: force F_z and moments M_y, M_x of the four actuators on the body
beyond F_nom each. Each mode takes the per-corner gains of the quarter car's
law (vga_fmu.vehicle.skyhook, (S1)-(S3)) times its modal sum S (S_z = 4,
S_theta = sum x_i^2 = 2 a^2 + 2 b^2, S_phi = sum y_i^2 = (t_f^2 + t_r^2) / 2), so
that for a body moving in one mode each corner sees the quarter-car law:

    F_z = -S_z (c_sky v_z + k_level h_f) - F_Iz,    F_Iz' = S_z ki_level h_f     (C2)
    M_y = -S_theta (c_sky theta' + k_att theta_s) - M_Iy + k_ff m (h - h_pc) a_x,
          M_Iy' = S_theta ki_att theta_s                                         (C3)
    M_x = -S_phi (c_sky phi' + k_att phi_s) - M_Ix - k_ff m (h - h_rc) a_y,
          M_Ix' = S_phi ki_att phi_s                                             (C4)

h_f is h_s through the levelling filter T_level h_f' = h_s - h_f ((S3); h_f =
h_s for T_level = 0). The feed-forward cancels the load-transfer moment of the
manoeuvre that passes through the suspension, -m (h - h_pc) a_x in pitch and
m (h - h_rc) a_y in roll ((F7), (F8): the part the roll and pitch centres do
not take to the wheels), as it builds up; the attitude integrals remove what remains (the tilted
weight m g h phi, the actuators' tracking error) so that the travels return to
zero and the VGAs' wishbones to alpha = 0 in a steady manoeuvre. The integrals
are bounded (|F_Iz| <= 4 F_level_max, |M_Iy| <= 2 L F_att_max, |M_Ix| <= (t_f +
t_r) F_att_max) and frozen while a corner's reference saturates.

Distribution to the corners (no warp): a force F_z without moment, a moment
without force,

    dF_FL,FR = F_z b / (2L) - M_y / (2L) +- r_f M_x / t_f                         (C5)
    dF_RL,RR = F_z a / (2L) + M_y / (2L) +- (1 - r_f) M_x / t_r

    F_ref,i = F_nom + dF_i / MR, bounded to [F_min, F_max]                       (C6)

(F_nom = m_l g; dF_i is a force at the wheel, and an actuator mounted with the
motion ratio MR gives MR times its force there; [F_min, F_max] the VGA's force
range at alpha = 0, (11), as the quarter car's Skyhook). State: h_f, F_Iz, M_Iy, M_Ix. The integrals and the
filter are advanced exactly for held inputs over a step (they are slow against
the 1 ms steps).

Model-based mode (``ride_model``; docs/full-vehicle.md, "Model-based ride control"): the
skyhook, levelling and attitude stiffnesses (c_sky, k_level, k_att) give way to the LQR law of
:mod:`vga_fmu.vehicle.ride_lqr`, designed at construction from the car's parameters and the
design inputs f_act_ride (the actuator's force bandwidth), rho_ride, w_s_ride, w_t_ride,
r_s_rear_ride (the rear travels' share of w_s_ride) and speed_ride; the integrals, the
levelling filter and the feed-forward stay:

    F_ref,i = F_nom + dF_i / MR + dF_lqr,i, bounded to [F_min, F_max]                 (C7)
    dF_lqr = -(K_s s + K_d d + K_v (v_z, theta', phi') + K_w z_u' + K_F F_m + K_P F_m,prev
               + K_u u_prev + K_x x_w)

(dF_i of (C5) with c_sky = k_level = k_att = 0; z_u,i' = v_b,i - s_i' the wheel velocities; d_i
the tyre deflections z_u,i - z_r,i; F_m the controller's model of the actuators' forces at this
communication point, F_m,prev at the last one, u_prev the last bounded reference F_ref - F_nom;
x_w the Wk filter of the seat acceleration). The design is the discrete LQR on the
co-simulation's exchange ((L5) of :mod:`vga_fmu.vehicle.ride_lqr`): the actuator continues
F_ref linearly from the last communication point through its force loop, and the car feels the
actuator's force one step later. The actuator model is that force loop over a step,

    F_m,k+1 = a F_m,k + (1 - a) u_k + b (u_k - u_k-1),  a = e^(-omega_act h),
    b = 1 - (1 - a) / (omega_act h)                                                     (C9)

(F' = omega_act (u_k + (u_k - u_k-1) s / h - F), exact). The seat acceleration is the controller's own estimate from (F4)-(F8)
and (F11) with the measured travels and travel rates, its actuator model and a_x, a_y:

    F_i = -k_s s_i - c_s s_i' + F_arb,i + MR F_m,i,   a_seat = z'' - x_s theta'' + y_s phi''        (C8)
    d_i = z - x_i theta + y_i phi - z_r,i - s_i                                               (F1), (F2)

with the tilted weight of (F7), (F8) from the body's heave z, pitch theta and roll phi (inertial)
and the road heights z_r,i under the wheels (an ideal stand-in for the tyre deflections: in a car
a wheel accelerometer's observer or a preview sensor). No accelerometer or tyre-load input: both
have direct feedthrough from the actuator forces or the road and would close an algebraic loop
through the actuators. x_w is advanced exactly over a step for its input held (the seat
acceleration at the communication point), F_m by (C9). Standard library only.
"""

from __future__ import annotations

import math

from ..parameters import Geometry, check, default
from .full_car import FullCarParameters
from .ride_lqr import lqr, wk_step
from .skyhook import F_range

#: the design inputs of the model mode (FullCarController parameters)
RIDE_PARAMETERS = ("f_act_ride", "rho_ride", "w_s_ride", "w_t_ride", "speed_ride", "r_s_rear_ride")
_DESIGNS: dict = {}  # (car, design inputs, step) -> gains: one design per process and parameter set


def ride_gains(p: FullCarParameters, f_act_ride: float, rho_ride: float, w_s_ride: float, w_t_ride: float,
               speed_ride: float, dt: float, r_s_rear_ride: float = 1.0) -> list:
    """The gains of (C7) for the car p and the design inputs, designed at the step dt (cached)."""
    key = (p, f_act_ride, rho_ride, w_s_ride, w_t_ride, speed_ride, dt, r_s_rear_ride)
    if key not in _DESIGNS:
        if len(_DESIGNS) > 16:
            _DESIGNS.clear()
        _DESIGNS[key] = lqr(p, f_act_ride, rho_ride, w_s_ride, w_t_ride, speed_ride, dt, r_s_rear_ride)[0]
    return _DESIGNS[key]


class FullCarControl:
    """The law (C1)-(C6) for the car ``p`` and the actuator geometry ``g``.

    Per-corner gains as the quarter car's Skyhook (c_sky, k_level, T_level, ki_level,
    F_level_max) and the attitude gains k_att, ki_att, F_att_max; k_ff the
    feed-forward gain; roll_split_f the front share r_f of the roll moment.
    """

    def __init__(self, p: FullCarParameters | None = None, g: Geometry | None = None,
                 gamma_max: float = default("gamma_max"), c_sky: float = default("c_sky"),
                 k_level: float = default("k_level"), T_level: float = default("T_level"),
                 ki_level: float = default("ki_level"), F_level_max: float = default("F_level_max"),
                 k_att: float = default("k_att"), ki_att: float = default("ki_att"),
                 F_att_max: float = default("F_att_max"), k_ff: float = default("k_ff"),
                 roll_split_f: float = default("roll_split_f"), ride_model: bool = False,
                 f_act_ride: float = default("f_act_ride"), rho_ride: float = default("rho_ride"),
                 w_s_ride: float = default("w_s_ride"), w_t_ride: float = default("w_t_ride"),
                 speed_ride: float = default("speed_ride"), r_s_rear_ride: float = default("r_s_rear_ride"),
                 dt_ride: float = 1e-3):
        self.p = p if p is not None else FullCarParameters()
        self.g = g if g is not None else Geometry()
        for name, v in (("c_sky", c_sky), ("k_level", k_level), ("T_level", T_level), ("ki_level", ki_level),
                        ("F_level_max", F_level_max), ("k_att", k_att), ("ki_att", ki_att),
                        ("F_att_max", F_att_max), ("k_ff", k_ff), ("roll_split_f", roll_split_f)):
            setattr(self, name, check(name, v))
        if self.roll_split_f > 1.0:
            raise ValueError(f"parameter roll_split_f = {roll_split_f}: must be at most 1")
        self.F_nom = self.g.m_l * self.g.g
        self.F_min, self.F_max = F_range(self.g, check("gamma_max", gamma_max))
        p = self.p
        self.L = p.a_f + p.b_r
        self.S_z = 4.0
        self.S_th = 2 * p.a_f ** 2 + 2 * p.b_r ** 2
        self.S_ph = (p.t_f ** 2 + p.t_r ** 2) / 2
        self.mh = (p.m_body * p.pitch_arm, p.m_body * p.roll_arm)
        self.bounds = (4 * F_level_max, 2 * self.L * F_att_max, (p.t_f + p.t_r) * F_att_max)
        self.h_f = self.F_Iz = self.M_Iy = self.M_Ix = 0.0
        self._a_f, self._b_r, self._t_f, self._t_r, self._MR = p.a_f, p.b_r, p.t_f, p.t_r, p.MR  # per step
        self.ride_model = bool(ride_model)
        self.F_m = [0.0] * 4
        self.F_m_prev = [0.0] * 4
        self.u_prev = [0.0] * 4
        self.x_w = [0.0] * 6
        self.K = None
        self._memo = None  # (inputs and state, unbounded references) of the last F_ref
        self._decay: dict = {}  # (h, T_level) -> e^(-h / T_level) (advance)
        if self.ride_model:
            design = {n: check(n, v) for n, v in zip(RIDE_PARAMETERS, (f_act_ride, rho_ride, w_s_ride, w_t_ride,
                                                                          speed_ride, r_s_rear_ride))}
            self.dt_ride = check("dt_control", dt_ride)
            self.K = ride_gains(p, dt=self.dt_ride, **design)
            self._omega_act = 2.0 * math.pi * design["f_act_ride"]
            self._steps: dict = {}

    def _step_map(self, h: float):
        """(a, b, Phi_w, Gam_w) over h: the actuator model's (C9) coefficients a = e^(-omega h),
        b = 1 - (1 - a) / (omega h), and the Wk filter's exact map for a held input."""
        m = self._steps.get(h)
        if m is None:
            if len(self._steps) > 8:
                self._steps.clear()
            wa = self._omega_act
            a = math.exp(-wa * h)
            m = self._steps[h] = (a, 1.0 - (1.0 - a) / (wa * h)) + wk_step(h)
        return m

    def get_state(self) -> list[float]:
        return ([self.h_f, self.F_Iz, self.M_Iy, self.M_Ix] + list(self.F_m) + list(self.F_m_prev)
                + list(self.u_prev) + list(self.x_w))

    def set_state(self, s) -> None:
        s = [float(v) for v in s]
        if len(s) != 22:
            raise ValueError(f"FullCarControl state has 22 values, got {len(s)}")
        self.h_f, self.F_Iz, self.M_Iy, self.M_Ix = s[:4]
        self.F_m, self.F_m_prev, self.u_prev, self.x_w = s[4:8], s[8:12], s[12:16], s[16:22]
        self._memo = None

    def corner_forces(self, travels, travel_rates) -> list[float]:
        """F_i of (C8) [N]: the suspension forces on the body, with the actuator model's F_m."""
        p = self.p
        s, sd = travels, travel_rates
        arb = (-p.k_arb_f * (s[0] - s[1]), p.k_arb_f * (s[0] - s[1]), -p.k_arb_r * (s[2] - s[3]),
               p.k_arb_r * (s[2] - s[3]))
        return [-p.k_s * s[i] - p.c_s * sd[i] + arb[i] + p.MR * self.F_m[i] for i in range(4)]

    def wheel_velocities(self, v_z, pitch_rate, roll_rate, travel_rates) -> list[float]:
        """z_u,i' = v_b,i - s_i' [m/s]."""
        return [v_z - x * pitch_rate + y * roll_rate - sd for (x, y), sd in zip(self.p.corners, travel_rates)]

    def tyre_deflections(self, travels, body, road) -> list[float]:
        """d_i of (C8) [m] from the travels, the body's (z, theta, phi) and the road heights."""
        z, th, ph = body
        return [z - x * th + y * ph - zr - s for (x, y), s, zr in zip(self.p.corners, travels, road)]

    def seat_acceleration(self, travels, travel_rates, body=(0.0, 0.0, 0.0), a_x=0.0, a_y=0.0) -> float:
        """(C8): the seat acceleration [m/s2] from the travels, travel rates, F_m, the body's attitude
        (z, theta, phi) and a_x, a_y."""
        p = self.p
        F = self.corner_forces(travels, travel_rates)
        mg = p.m_body * p.g
        z2 = sum(F) / p.m_body
        th2 = (-sum(x * f for (x, _), f in zip(p.corners, F)) - p.m_body * p.pitch_arm * a_x
               + mg * p.pitch_arm * body[1]) / p.I_yy
        ph2 = (sum(y * f for (_, y), f in zip(p.corners, F)) + p.m_body * p.roll_arm * a_y
               + mg * p.roll_arm * body[2]) / p.I_xx
        return z2 - p.x_seat * th2 + p.y_seat * ph2

    def lqr_force(self, v_z, pitch_rate, roll_rate, travels, travel_rates, body, road) -> list[float]:
        """dF_lqr of (C7) [N] per corner (zero unless in the model mode)."""
        if self.K is None:
            return [0.0] * 4
        y = (list(travels) + self.tyre_deflections(travels, body, road)
             + [v_z, pitch_rate, roll_rate] + self.wheel_velocities(v_z, pitch_rate, roll_rate, travel_rates)
             + self.F_m + self.F_m_prev + self.u_prev + self.x_w)
        return [-sum(k * v for k, v in zip(row, y)) for row in self.K]

    def _advance_model(self, F, h, travels, travel_rates, body, a_x, a_y) -> None:
        """The model mode's part of :meth:`advance`: x_w and F_m of (C7) over h, for the unbounded F."""
        a, b, Pw, Gw = self._step_map(h)
        lo, hi = self.F_min, self.F_max
        u = [(lo if f < lo else hi if f > hi else f) - self.F_nom for f in F]
        acc = self.seat_acceleration(travels, travel_rates, body, a_x, a_y)
        self.x_w = [sum(p * x for p, x in zip(P, self.x_w)) + g * acc for P, g in zip(Pw, Gw)]
        F_m = [a * f + (1.0 - a) * v + b * (v - v0) for f, v, v0 in zip(self.F_m, u, self.u_prev)]  # (C9)
        self.F_m_prev, self.F_m, self.u_prev = self.F_m, F_m, u

    def modal_travels(self, travels) -> tuple[float, float, float]:
        """(h_s, theta_s, phi_s) of (C1)."""
        fl, fr, rl, rr = travels
        return ((fl + fr + rl + rr) / 4, ((rl + rr) - (fl + fr)) / (2 * self.L),
                ((fl - fr) / self._t_f + (rl - rr) / self._t_r) / 2)

    def _unbounded(self, v_z, pitch_rate, roll_rate, travels, a_x, a_y, travel_rates=(0.0,) * 4,
                   body=(0.0,) * 3, road=(0.0,) * 4) -> list[float]:
        h_s, th_s, ph_s = self.modal_travels(travels)
        h = self.h_f if self.T_level > 0.0 else h_s
        mh_x, mh_y = self.mh  # m (h - h_pc), m (h - h_rc)
        c, kl, ka = (0.0, 0.0, 0.0) if self.ride_model else (self.c_sky, self.k_level, self.k_att)
        F_z = -self.S_z * (c * v_z + kl * h) - self.F_Iz  # (C2)
        M_y = -self.S_th * (c * pitch_rate + ka * th_s) - self.M_Iy + self.k_ff * mh_x * a_x  # (C3)
        M_x = -self.S_ph * (c * roll_rate + ka * ph_s) - self.M_Ix - self.k_ff * mh_y * a_y  # (C4)
        L, rf = self.L, self.roll_split_f
        front = F_z * self._b_r / (2 * L) - M_y / (2 * L)  # (C5)
        rear = F_z * self._a_f / (2 * L) + M_y / (2 * L)
        rx_f, rx_r = rf * M_x / self._t_f, (1.0 - rf) * M_x / self._t_r
        F0, r = self.F_nom, 1.0 / self._MR  # (C6): wheel forces to actuator forces
        out = [F0 + front * r + rx_f * r, F0 + front * r - rx_f * r, F0 + rear * r + rx_r * r,
               F0 + rear * r - rx_r * r]
        if self.K is not None:  # (C7)
            out = [f + d for f, d in zip(out, self.lqr_force(v_z, pitch_rate, roll_rate, travels, travel_rates,
                                                             body, road))]
        return out

    def F_ref(self, v_z, pitch_rate, roll_rate, travels, a_x=0.0, a_y=0.0, travel_rates=(0.0,) * 4,
              body=(0.0,) * 3, road=(0.0,) * 4) -> list[float]:
        """The four references (C6), or (C7) in the model mode [N], FL, FR, RL, RR (travel_rates, body =
        (z, theta, phi) and road = z_r,i: the model mode only)."""
        key = (v_z, pitch_rate, roll_rate, travels, a_x, a_y, travel_rates, body, road) + self._state_key()
        F = self._unbounded(v_z, pitch_rate, roll_rate, travels, a_x, a_y, travel_rates, body, road)
        self._memo = (key, F)
        lo, hi = self.F_min, self.F_max
        return [lo if f < lo else hi if f > hi else f for f in F]

    def _state_key(self) -> tuple:
        """What of the state the unbounded law depends on (the memo of :meth:`F_ref` for :meth:`advance`)."""
        return (self.h_f, self.F_Iz, self.M_Iy, self.M_Ix, self.F_m, self.F_m_prev, self.u_prev, self.x_w)

    def advance(self, v_z, pitch_rate, roll_rate, travels, a_x, a_y, h: float, travel_rates=(0.0,) * 4,
                body=(0.0,) * 3, road=(0.0,) * 4) -> None:
        """Advance the filter and the integrals over h [s] with the inputs held (exact for held inputs);
        in the model mode also F_m and x_w of (C7)."""
        key = (v_z, pitch_rate, roll_rate, travels, a_x, a_y, travel_rates, body, road) + self._state_key()
        memo = self._memo
        if memo is not None and memo[0] == key:  # F_ref at these inputs and this state (the host's last read)
            F = memo[1]
        else:
            F = self._unbounded(v_z, pitch_rate, roll_rate, travels, a_x, a_y, travel_rates, body, road)
        self._memo = None  # the state changes
        if self.K is not None:
            self._advance_model(F, h, travels, travel_rates, body, a_x, a_y)
        h_s, th_s, ph_s = self.modal_travels(travels)
        T = self.T_level
        if T > 0.0:
            a = self._decay.get((h, T))  # e^(-h / T): one exp per step length
            if a is None:
                if len(self._decay) > 8:
                    self._decay.clear()
                a = self._decay[(h, T)] = math.exp(-h / T)
            area_h = h_s * h + (self.h_f - h_s) * T * (1.0 - a)  # integral of h_f over the step
            h_f = h_s + (self.h_f - h_s) * a
        else:
            area_h, h_f = h_s * h, h_s
        lo, hi = self.F_min, self.F_max
        if lo <= F[0] <= hi and lo <= F[1] <= hi and lo <= F[2] <= hi and lo <= F[3] <= hi:  # conditional integration
            bz, by, bx = self.bounds
            v = self.F_Iz + self.S_z * self.ki_level * area_h
            self.F_Iz = -bz if v < -bz else bz if v > bz else v
            v = self.M_Iy + self.S_th * self.ki_att * th_s * h
            self.M_Iy = -by if v < -by else by if v > by else v
            v = self.M_Ix + self.S_ph * self.ki_att * ph_s * h
            self.M_Ix = -bx if v < -bx else bx if v > bx else v
        self.h_f = h_f
