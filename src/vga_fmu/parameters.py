"""The paper's parameter set (Tables I-III) in SI units, in one place.

Every parameter is declared once in :data:`PARAMETERS` with its default value,
SI unit, description, source (table or equation of the paper, or the section
of docs/model.md where a value the paper leaves open is settled) and the rule it
must satisfy. The parameter groups below (one per physical part) take their
defaults from that table and refuse invalid values with a message naming the
parameter and the rule. Derived values (``l_s0`` by (5), ``F_s0`` by (15)) are
computed, never typed in. A new FMU's parameter is declared where it is used, in its physics or
slave module (:func:`declare_parameter`): it joins the same tables, and a name declared twice with
another meaning is refused.

Standard library only: this module is bundled into the FMUs.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, fields
from functools import cached_property

# rules
POSITIVE = "positive"  # > 0
NONNEGATIVE = "nonnegative"  # >= 0
ANY = "any"  # any finite value


def at_least(lo: float, why: str) -> tuple:
    """Rule: a finite value >= ``lo``; ``why`` (the bound's reason) goes into the message."""
    return ("min", float(lo), why)


def within(lo: float, hi: float, why: str) -> tuple:
    """Rule: a finite value in [``lo``, ``hi``]; ``why`` (the bounds' reason) goes into the message."""
    return ("range", float(lo), float(hi), why)


#: The most internal substeps one communication step may take (an FMU refuses a longer step with
#: a logged reason instead of running it; docs/model.md, "FMU semantics"): 0.1 s at the default
#: 1e-4 s substeps in some 50 ms of CPU for the drive, 1 s at the vehicle's 1e-5 s; a longer
#: step would block the host for seconds to hours without a word.
MAX_SUBSTEPS = 100_000

#: The longest communication step any FMU takes [s] (11.6 days; a longer one is refused with a
#: logged reason): up to there the time t + h, a double, still resolves the finest internal step
#: (1e-7 s) to 0.1 %, and no model here holds its inputs meaningfully for longer.
MAX_STEP = 1e6

# the smallest internal steps: below them the result no longer changes (the integration is exact
# or second order at the fastest time scale) and only the cost grows (docs/model.md, "Drive integration")
_DT_MAX_MIN = at_least(1e-7, "the drive's finest useful substep: the fine reference of docs/model.md uses "
                             "1e-6 s, the bristle and current updates are exact for a frozen speed")
_DT_CONTROL_MIN = at_least(1e-6, "a 1 MHz controller sample rate, 2000 times the 500 Hz current-loop "
                                 "bandwidth")
_DT_VEHICLE_MIN = at_least(1e-6, "1e-5 of the 11 Hz wheel-hop period, integrated by the trapezoidal rule")
_DT_EM_MIN = at_least(1e-6, "a 1 MHz current-loop sample rate, omega_c dt_em = 0.0013")
# the road generator's cost is the number of harmonics, about road_length * n_max: at most 1e6
# (the master's own road signals allow 2e4, vga_fmu.cosim.signals.MAX_HARMONICS)
_ROAD_LENGTH = within(1e-6, 1e5, "100 km, the longest record the master's 20000 harmonics allow for a band up to "
                                 "0.2 cycles/m; with n_max <= 10 cycles/m at most 1e6 harmonics")
_N_MAX = within(1e-6, 10.0, "a 0.1 m wavelength, beyond the ISO 8608 band (2.83 cycles/m): the tyre's "
                            "contact patch filters shorter waves")


@dataclass(frozen=True)
class ParameterInfo:
    """Metadata of one parameter: default value, unit, description, source, rule, physical range.

    ``limits`` is the declared physical range (min, max, reason) of :data:`RANGES`: the ``min`` and
    ``max`` of the parameter in every model description, enforced by :func:`check` besides the rule.
    """

    name: str
    value: float
    unit: str
    description: str
    source: str
    rule: str | tuple = POSITIVE
    limits: tuple | None = None


def _p(name, value, unit, description, source, rule=POSITIVE):
    return ParameterInfo(name, value, unit, description, source, rule)


#: The current-loop design (docs/model.md, "Current-loop gains"): cancel the
#: electrical pole R/L and place the closed-loop current bandwidth at
#: ``CURRENT_LOOP_BANDWIDTH_HZ``. P_m, I_m act on the moment error
#: M_ref - M_rel of Fig. 8, so they carry V/(N.m).
CURRENT_LOOP_BANDWIDTH_HZ = 500.0
_OMEGA_C = 2.0 * math.pi * CURRENT_LOOP_BANDWIDTH_HZ
_K, _R, _L = 0.1, 0.13, 2.5e-4

PARAMETERS: dict[str, ParameterInfo] = {
    p.name: p
    for p in (
        # Table I: actuator geometry and load
        _p("c_a", 15.8e3, "N/m", "Stiffness of the actuator spring", "Table I (15.8 N/mm)"),
        _p("m_l", 350.0, "kg", "Nominal design load (suspended mass on the actuator)", "Table I"),
        _p("g", 9.81, "m/s2", "Gravitational acceleration", "Table I"),
        _p("h0", 0.2, "m", "Height of the string hole above the wishbone pivot line", "Table I"),
        _p("l", 0.15, "m", "Wishbone length (joint to the point where F_act acts)", "Table I"),
        _p("l_a", 0.075, "m", "Distance from the wishbone joint to the motor axis", "Table I"),
        _p("l_b", 0.05, "m", "Length of the rotating arm", "Table I"),
        # Table II: motor
        _p("K", 0.1, "V.s/rad", "Motor constant (back-EMF and torque constant)", "Table II, (18), (20)"),
        _p("R", 0.13, "Ohm", "Motor resistance", "Table II, (17)"),
        _p("L", 2.5e-4, "H", "Motor inductance", "Table II, (17)"),
        _p("i", 59.0, "1", "Reductor gear ratio omega_m / gamma_dot", "Table II, (13)"),
        _p("J_r", 0.70, "kg.m2", "Inertia of motor, reductor and arm, seen at the arm", "Table II, (14), (31)"),
        _p("I_max", 75.0, "A", "Current limit", "Table II, (25)"),
        _p("U_max", 42.0, "V", "Voltage limit", "Table II, (25)"),
        # Table II: LuGre friction (units: docs/model.md, "Units of Table II")
        _p("s0", 15.0, "N.m/rad", "LuGre bristle stiffness", "Table II, (21)"),
        _p("s1", 0.1, "N.m.s/rad", "LuGre bristle damping", "Table II, (21)", NONNEGATIVE),
        _p("s2", 4e-3, "N.m.s/rad", "LuGre viscous friction coefficient", "Table II, (21)", NONNEGATIVE),
        _p("F_c", 0.2, "N.m", "LuGre Coulomb friction moment", "Table II, (23)"),
        _p("F_s", 0.555, "N.m", "LuGre static (stiction) friction moment", "Table II, (23)"),
        _p("omega_s", 11.8, "rad/s", "LuGre Stribeck velocity", "Table II, (23)"),
        # Table III: angle controller (30); acts on the motor shaft (docs/model.md)
        _p("P_a", 1500.0, "N.m/rad", "Angle controller gain (motor-shaft moment per rad)", "Table III, (30)"),
        _p("D_a", 4.49, "rad/s", "Angle controller lead-lag zero", "Table III, (30)"),
        _p("L_a", 94.25, "rad/s", "Angle controller lead-lag pole", "Table III, (30)"),
        _p("I_a", 4.49, "N.m/(rad.s)", "Angle controller integral gain", "Table III, (30)", NONNEGATIVE),
        _p("I_a_max", 6.0, "N.m", "Anti-windup limit of the angle integral part", "Table III, (30)"),
        # Table III: force controller (33), (34)
        _p("P_f", 0.00026, "rad/N", "Force controller gain", "Table III, (33)"),
        _p("D_f", 10.47, "rad/s", "Force controller lead-lag zero", "Table III, (33)"),
        _p("L_f", 94.24, "rad/s", "Force controller lead-lag pole", "Table III, (33)"),
        _p("I_f", 0.0063, "rad/(N.s)", "Force controller integral gain", "Table III, (33)", NONNEGATIVE),
        _p("I_f_max", 1.57, "rad", "Anti-windup limit of the force integral part", "Table III, (33)"),
        _p("gamma_max", math.pi / 2, "rad", "Bound on the arm angle reference", "(34), Section III"),
        # drive simulation settings (docs/model.md, "Drive integration")
        _p("gamma_start", 0.0, "rad", "Arm angle at the start (drive at rest, I = z = 0)", "initial condition", ANY),
        _p("dt_control", 1e-4, "s", "Sample time of the controllers in the in-process cascade", "docs/model.md",
           _DT_CONTROL_MIN),
        _p("dt_max", 1e-4, "s", "Largest internal substep of the drive integration", "docs/model.md", _DT_MAX_MIN),
        # current controller (26)-(29): gains designed here (not in the paper)
        _p("P_m", _L * _OMEGA_C / _K, "V/(N.m)", "Current PI proportional gain on the moment error",
           "designed: L*omega_c/K, docs/model.md"),
        _p("I_m", _R * _OMEGA_C / _K, "V/(N.m.s)", "Current PI integral gain on the moment error",
           "designed: R*omega_c/K, docs/model.md", NONNEGATIVE),
        # vehicle integration: quarter car and skyhook, docs/vehicle-integration.md.
        # Not from the paper: a passenger-car corner with m_s = m_l (Table I) and the
        # ride targets of Gillespie, Fundamentals of Vehicle Dynamics (SAE 1992), ch. 5.
        _p("m_s", 350.0, "kg", "Sprung (body) mass of the quarter car",
           "= m_l of Table I; docs/vehicle-integration.md"),
        _p("m_u", 45.0, "kg", "Unsprung (wheel) mass of the quarter car",
           "m_u/m_s = 0.13; docs/vehicle-integration.md"),
        _p("k_s", 20e3, "N/m", "Passive suspension spring stiffness (at the wheel)",
           "body mode 1.15 Hz; docs/vehicle-integration.md", NONNEGATIVE),
        _p("c_s", 1500.0, "N.s/m", "Passive suspension damping (at the wheel)",
           "damping ratio 0.28; docs/vehicle-integration.md", NONNEGATIVE),
        _p("k_t", 200e3, "N/m", "Vertical tyre stiffness",
           "10 k_s, wheel hop 11 Hz; docs/vehicle-integration.md"),
        _p("c_t", 0.0, "N.s/m", "Vertical tyre damping (commonly neglected)",
           "docs/vehicle-integration.md", NONNEGATIVE),
        _p("MR", 1.0, "1", "Motion ratio of the actuator: its travel per unit wheel travel (the wheel "
           "force is MR F_act)", "mounting choice; 1: the actuator acts at the wheel, as in the paper's "
           "Fig. 2; docs/vehicle-integration.md, \"Motion ratio\""),
        _p("dt_vehicle", 2.5e-4, "s", "Largest internal substep of the quarter-car integration "
           "(implicit trapezoidal rule)", "docs/vehicle-integration.md", _DT_VEHICLE_MIN),
        _p("c_sky", 2500.0, "N.s/m", "Skyhook damping coefficient on the body velocity",
           "about half the critical damping of the body; docs/vehicle-integration.md", NONNEGATIVE),
        # ride-height levelling of the skyhook law, vga_fmu.skyhook (S1)-(S3): designed
        # for a body carried by the VGA alone (k_s = 0), docs/vehicle-integration.md, section 5
        _p("k_level", 4000.0, "N/m", "Levelling stiffness on the filtered suspension travel (0: none)",
           "designed: (c_s + c_sky)/(4 T_level), critically damped levelling; docs/vehicle-integration.md",
           NONNEGATIVE),
        _p("T_level", 0.25, "s", "Time constant of the levelling filter on the suspension travel (0: unfiltered)",
           "designed: levelling bandwidth 1/(2 T_level) = 0.32 Hz, 10 mm back to 1 mm in 2 s; "
           "docs/vehicle-integration.md", NONNEGATIVE),
        _p("ki_level", 200.0, "N/(m.s)", "Levelling integral gain on the filtered suspension travel (0: none)",
           "designed: k_level / ki_level = 20 s, a slow integral; docs/vehicle-integration.md", NONNEGATIVE),
        _p("F_level_max", 1500.0, "N", "Bound on the levelling integral force (anti-windup)",
           "designed: a payload of +-150 kg, leaving 0.8 kN of the force range at alpha = 0 for the ride; "
           "docs/vehicle-integration.md", NONNEGATIVE),
        # road inputs: the RoadProfile FMU, vga_fmu.roadgen, docs/vehicle-integration.md
        _p("speed", 80.0 / 3.6, "m/s", "Vehicle speed over the road", "80 km/h; docs/vehicle-integration.md"),
        _p("Gd_n0", 256e-6, "m3", "ISO 8608 displacement PSD Gd(n0) at n0 = 0.1 cycles/m (class C: 256e-6; "
           "0: no random profile)", "ISO 8608 class C (geometric mean); vga_fmu.roadgen", NONNEGATIVE),
        _p("road_length", 250.0, "m", "Record length L of the random profile: frequencies k/L, repeats after L",
           "vga_fmu.roadgen (G1)", _ROAD_LENGTH),
        _p("road_seed", 0.0, "1", "Seed of the random profile's phases (a whole number)",
           "vga_fmu.roadgen (G1)", NONNEGATIVE),
        _p("n_min", 0.011, "1/m", "Lowest spatial frequency of the random profile (cycles/m)",
           "ISO 8608 band; vga_fmu.roadgen"),
        _p("n_max", 2.83, "1/m", "Highest spatial frequency of the random profile (cycles/m)",
           "ISO 8608 band; vga_fmu.roadgen", _N_MAX),
        _p("waviness", 2.0, "1", "ISO 8608 waviness w of Gd(n) = Gd(n0) (n/n0)^-w", "ISO 8608", ANY),
        _p("event_x0", 10.0, "m", "Distance at which the bump or pothole starts", "vga_fmu.roadgen (G2)", ANY),
        _p("event_length", 0.5, "m", "Length of the raised-cosine bump or pothole", "vga_fmu.roadgen (G2)"),
        _p("event_height", 0.0, "m", "Height of the bump (negative: depth of a pothole; 0: no event)",
           "vga_fmu.roadgen (G2)", ANY),
        _p("road_delay", 0.0, "s", "Delay of the road (a rear wheel: wheelbase / speed); flat before it",
           "vga_fmu.roadgen (G4)", NONNEGATIVE),
        # full vehicle: FullCar, vga_fmu.vehicle.full_car (F1)-(F11); docs/full-vehicle.md,
        # "Parameters". A mid-size saloon after the BMW 530i (E60) of the electromagnetic-suspension
        # study of Gysen et al., IEEE TVT 59(3), 2010: published dimensions where stated, otherwise
        # documented estimates. The corners (m_u, k_s, c_s, k_t, c_t, l, m_l) are the quarter car's.
        _p("m_body", 1400.0, "kg", "Sprung (body) mass of the full car",
           "estimate: 1570 kg kerb mass of a 530i (E60) less 4 x 45 kg unsprung; = 4 m_l, "
           "docs/full-vehicle.md"),
        _p("I_xx", 520.0, "kg.m2", "Roll moment of inertia of the body about its centre of gravity",
           "estimate: radius of gyration 0.61 m (0.39 of the mean track); docs/full-vehicle.md"),
        _p("I_yy", 2600.0, "kg.m2", "Pitch moment of inertia of the body about its centre of gravity",
           "estimate: dynamic index I_yy/(m_body a_f b_r) = 0.89; docs/full-vehicle.md"),
        _p("a_f", 1.444, "m", "Distance from the centre of gravity to the front axle",
           "530i (E60) wheelbase 2.888 m with the 50:50 axle load split BMW states; docs/full-vehicle.md"),
        _p("b_r", 1.444, "m", "Distance from the centre of gravity to the rear axle",
           "530i (E60) wheelbase 2.888 m, 50:50; docs/full-vehicle.md"),
        _p("t_f", 1.558, "m", "Front track", "530i (E60) front track 1558 mm; docs/full-vehicle.md"),
        _p("t_r", 1.582, "m", "Rear track", "530i (E60) rear track 1582 mm; docs/full-vehicle.md"),
        _p("h_cg", 0.55, "m", "Height of the body's centre of gravity above the ground",
           "estimate for a saloon (0.50 to 0.57 m); docs/full-vehicle.md", NONNEGATIVE),
        _p("h_rc_f", 0.05, "m", "Height of the front roll centre above the ground",
           "saloon: the middle of the production range 0 to 100 mm at the front (RACE software, "
           "'Roll centre height'); docs/full-vehicle.md, \"Suspension geometry\"", ANY),
        _p("h_rc_r", 0.10, "m", "Height of the rear roll centre above the ground",
           "saloon: the middle of the production range 50 to 150 mm at the rear (RACE software, "
           "'Roll centre height'); docs/full-vehicle.md, \"Suspension geometry\"", ANY),
        _p("h_pc", 0.11, "m", "Height of the pitch centre above the ground (anti-dive and anti-lift: "
           "h_pc / h_cg of the longitudinal load transfer bypasses the springs)",
           "20 % anti-dive at h_cg = 0.55 m: moderate anti-dive of 20 to 25 %, street cars below 30 % "
           "(Paddocklink, 'Anti-dive and anti-squat'); docs/full-vehicle.md, \"Suspension geometry\"", ANY),
        _p("k_arb_f", 15e3, "N/m", "Front anti-roll bar rate at the wheels (on the left-right travel difference)",
           "estimate: roll gradient 5.3 deg/g of the passive car; docs/full-vehicle.md", NONNEGATIVE),
        _p("k_arb_r", 9e3, "N/m", "Rear anti-roll bar rate at the wheels (on the left-right travel difference)",
           "estimate: 60 % of the bar roll stiffness at the front; docs/full-vehicle.md", NONNEGATIVE),
        _p("x_seat", 0.1, "m", "Driver's seat ahead of the centre of gravity",
           "estimate: hip point 1.35 m behind the front axle; docs/full-vehicle.md", ANY),
        _p("y_seat", 0.37, "m", "Driver's seat left of the centre of gravity (left-hand drive)",
           "estimate: half the interior width; docs/full-vehicle.md", ANY),
        # suspension control of the full car: vga_fmu.vehicle.suspension (C1)-(C6); the
        # heave part uses c_sky, k_level, T_level, ki_level, F_level_max per corner, as the Skyhook
        _p("k_att", 0.0, "N/m", "Attitude stiffness on the roll and pitch travel modes, per corner equivalent "
           "(0: attitude by the feed-forward and the integral alone)",
           "designed: 0, a stiffness on the roll and pitch travel stiffens the ride band (4-8 Hz); the "
           "integral ki_att holds the attitude below 0.3 Hz; docs/full-vehicle.md, \"Never worse than "
           "passive\"", NONNEGATIVE),
        _p("ki_att", 40e3, "N/(m.s)", "Attitude integral gain on the roll and pitch travel modes, per corner "
           "equivalent", "designed: k_att / ki_att = 0.5 s; docs/full-vehicle.md", NONNEGATIVE),
        _p("F_att_max", 1800.0, "N", "Bound on each attitude integral, as a force per corner",
           "designed: 1.5 times the roll load transfer per corner at 0.5 g; docs/full-vehicle.md", NONNEGATIVE),
        _p("k_ff", 1.0, "1", "Gain of the load-transfer feed-forward from a_x and a_y (1: the whole of it)",
           "designed; docs/full-vehicle.md", NONNEGATIVE),
        _p("roll_split_f", 0.5, "1", "Share of the roll moment demand given to the front axle",
           "designed: equal; docs/full-vehicle.md", NONNEGATIVE),
        # model-based ride control (FullCarController ride_model): the LQR of vga_fmu.vehicle.ride_lqr
        # (L1)-(L4), designed at initialisation from the car's parameters and these design inputs;
        # the weights are chosen by vga_fmu.vehicle.ride_design.design (docs/full-vehicle.md,
        # "Model-based ride control")
        _p("f_act_ride", 200.0, "Hz", "Force bandwidth of the actuators in the ride design model (first-order lag)",
           "designed: the EM actuator's current loop, omega_c = 2 pi 200 Hz; for the VGA its measured force "
           "loop; docs/full-vehicle.md, \"Model-based ride control\""),
        _p("rho_ride", 0.01, "1", "Force weight of the ride design: the cost of (F_ref - F_nom)^2 / (m_l g)^2 "
           "against the Wk-weighted seat acceleration in (m/s2)^2", "designed: the comfort-power trade-off; "
           "docs/full-vehicle.md, \"Model-based ride control\""),
        _p("w_s_ride", 0.1734, "1", "Travel weight of the ride design: the cost of sum s_i^2 / (0.01 m)^2",
           "designed by vga_fmu.vehicle.ride_design.design for the EM car at 80 km/h: travel and tyre load "
           "within 0.95 of the passive car's; docs/full-vehicle.md", NONNEGATIVE),
        _p("w_t_ride", 1.734, "1", "Tyre-load weight of the ride design: the cost of sum F_tyre,i^2 / (m_l g)^2",
           "designed by vga_fmu.vehicle.ride_design.design, as w_s_ride", NONNEGATIVE),
        _p("speed_ride", 80.0 / 3.6, "m/s", "Design speed of the ride design (its road model's lower band edge)",
           "80 km/h, the shipped scenario's; docs/full-vehicle.md"),
        _p("r_s_rear_ride", 1.0, "1", "Rear travels' share of the travel weight of the ride design: the rear "
           "corners' travel costs w_s_ride r_s_rear_ride",
           "designed by vga_fmu.vehicle.ride_design.design, as w_s_ride: the bounds bind at the front corners; "
           "docs/ride-control.md", NONNEGATIVE),
        # direct-drive electromagnetic baseline: EmActuator, vga_fmu.vehicle.em_actuator
        # (M1)-(M6), a tubular permanent-magnet actuator with a passive spring carrying the static
        # load after Gysen et al., IEEE TVT 59(3), 2010; the values are documented estimates
        # (docs/full-vehicle.md, "The electromagnetic baseline")
        _p("K_em", 100.0, "N/A", "Force constant of the electromagnetic actuator (= back-EMF constant, V.s/m)",
           "estimate: motor constant K_em/sqrt(R_em) = 100 N/sqrt(W); docs/full-vehicle.md"),
        _p("R_em", 1.0, "Ohm", "Winding resistance of the electromagnetic actuator",
           "estimate; docs/full-vehicle.md"),
        _p("L_em", 0.01, "H", "Winding inductance of the electromagnetic actuator",
           "estimate: electrical time constant 10 ms; docs/full-vehicle.md"),
        _p("I_max_em", 40.0, "A", "Current limit of the electromagnetic actuator",
           "estimate: peak force 4 kN; docs/full-vehicle.md"),
        _p("U_max_em", 100.0, "V", "Voltage rating of the electromagnetic actuator's winding and amplifier (the "
           "terminal voltage is limited by the lower of it and the bus, U_bus - (2 R_on + R_series)|I|, (M2a))",
           "estimate: back EMF at 0.5 m/s plus R_em I_max_em, with margin; on the 48 V bus the bridge limits "
           "first; docs/full-vehicle.md"),
        _p("P_em", 0.01 * 2 * math.pi * 200.0, "V/A", "Current-loop proportional gain of the electromagnetic "
           "actuator", "designed: L_em omega_c, omega_c = 2 pi 200 Hz; docs/full-vehicle.md"),
        _p("I_em", 1.0 * 2 * math.pi * 200.0, "V/(A.s)", "Current-loop integral gain of the electromagnetic "
           "actuator", "designed: R_em omega_c (cancels the pole R_em/L_em); docs/full-vehicle.md", NONNEGATIVE),
        _p("dt_em", 1e-4, "s", "Sample time of the electromagnetic actuator's current loop",
           "designed: omega_c dt_em = 0.13; docs/full-vehicle.md", _DT_EM_MIN),
        # drive/converter between an actuator's terminals and the vehicle's DC bus (vga_fmu.converter,
        # (B1)-(B4); docs/full-vehicle.md, "Bus power"): an H-bridge of four automotive 80 V MOSFETs
        # (Infineon OptiMOS 5 IAUS300N08S5N012 datasheet, rev. 1.0, 2018: R_DS(on) 1.0 typ / 1.2 max
        # mOhm at 25 C, rise 19 ns and fall 55 ns), the same for the VGA and the EM actuator
        _p("U_bus", 48.0, "V", "DC bus voltage the actuator's drive is fed from",
           "48 V mild-hybrid bus (ISO 21780 nominal); docs/full-vehicle.md"),
        _p("R_on", 2.0e-3, "Ohm", "On-resistance of one switch of the drive's H-bridge (two conduct at a time)",
           "IAUS300N08S5N012: 1.2 mOhm max at 25 C, times 1.7 for a 125 C junction; docs/full-vehicle.md",
           NONNEGATIVE),
        _p("t_sw", 1.0e-7, "s", "Switching time per PWM period (turn-on plus turn-off overlap of U_bus and I)",
           "IAUS300N08S5N012: t_r + t_f = 74 ns, rounded up for an EMC-limited gate drive; "
           "docs/full-vehicle.md", NONNEGATIVE),
        _p("f_sw", 20e3, "Hz", "PWM switching frequency of the drive",
           "20 kHz: above the audible band, 40 times the VGA's 500 Hz current-loop bandwidth; docs/full-vehicle.md",
           NONNEGATIVE),
        _p("R_series", 5.0e-3, "Ohm", "Series resistance of the winding current's path outside the winding "
           "and the switches: current shunt, board and the cable to the actuator",
           "estimate: shunt 0.5 mOhm, board and connectors 1.5 mOhm, 2 x 0.3 m of 4 mm2 copper cable "
           "3.0 mOhm (IEC 60228 class 5: 4.95 mOhm/m); bracket 2-10 mOhm; docs/full-vehicle.md", NONNEGATIVE),
        _p("P_idle", 1.0, "W", "Idle loss of the drive while enabled (controller, gate driver, current sensing, "
           "CAN, the drive's 48 V to 5 V supply)",
           "estimate from datasheets: TMS320F280039C-Q1 88 mA typ at 3.3 V through a 5 V LDO 0.44 W, "
           "TCAN1044-Q1 half dominant 0.12 W, gate charge 0.14 W (IAUS300N08S5N012), gate driver and "
           "sensing 0.13 W, over a 48 V buck at 85 %: 1.0 W; bracket 0.5-3 W; docs/full-vehicle.md",
           NONNEGATIVE),
        _p("I_bus_max", 30.0, "A", "Bus current limit of one drive (reported: the time above it is counted)",
           "estimate: a 30 A fused 48 V branch per corner (1.44 kW); docs/full-vehicle.md"),
        # the VGA's hold (vga_fmu.actuator, (H1)-(H2); docs/full-vehicle.md, "The VGA's hold"): zero
        # current while the stiction of the reductor holds the arm and the force error is small
        _p("F_hold", 20.0, "N", "Force error band within which a resting arm is held by stiction alone",
           "designed: 1.7 % of the 1.2 kN roll load per corner at 0.5 g; docs/full-vehicle.md", NONNEGATIVE),
        _p("dF_ref_hold", 200.0, "N/s", "Force reference rate below which the hold may engage (a steady manoeuvre)",
           "designed: 10 F_hold per second; a rough road's references change by kN/s; docs/full-vehicle.md",
           NONNEGATIVE),
        _p("gamma_dot_hold", 0.01, "rad/s", "Arm speed below which the arm counts as resting (for the hold)",
           "designed: 0.6 rad/s at the motor, 5 % of the Stribeck speed omega_s; docs/full-vehicle.md",
           NONNEGATIVE),
    )
}


_PI = math.pi
_TURN = "one turn either way, as the gamma input range"

#: The declared physical range of every parameter: name -> (min, max, reason) [SI]. A value outside
#: is refused naming the parameter (:func:`check`), in the library, in ``vga-fmu validate --set`` and
#: in every FMU, whose model description carries it as ``min``/``max``. Each range spans what a
#: device or vehicle of that kind can have, with a factor of about 100 or more of room around the
#: value used here where physics sets no tighter bound, and keeps every product the models form
#: finite over a run (docs/model.md, "Parameter ranges").
RANGES: dict[str, tuple[float, float, str]] = {
    # Table I
    "c_a": (100.0, 1e7, "0.1 N/mm (a light return spring) to 10 kN/mm, 200 times a car's road spring; Table I: "
                        "15.8 N/mm"),
    "m_l": (1.0, 1e5, "a 1 kg test-bench load to 100 t, a heavy truck's whole mass on one corner"),
    "g": (0.1, 100.0, "a tenth of the Moon's gravity to 10 g, for benches that scale the load"),
    "h0": (1e-3, 10.0, "a 1 mm to 10 m linkage; Table I: 0.2 m"),
    "l": (1e-3, 10.0, "a 1 mm to 10 m wishbone; Table I: 0.15 m"),
    "l_a": (1e-3, 10.0, "as l (and smaller than l)"),
    "l_b": (1e-3, 10.0, "as h0; Table I: 0.05 m"),
    # Table II: motor
    "K": (1e-4, 100.0, "a micro motor's 0.1 mV.s/rad to 100 V.s/rad, beyond large traction motors; Table II: 0.1"),
    "R": (1e-4, 1e3, "0.1 mOhm (traction motor) to 1 kOhm (a tiny winding); Table II: 0.13 Ohm"),
    "L": (1e-7, 10.0, "0.1 uH to 10 H; Table II: 0.25 mH"),
    "i": (0.01, 1e4, "a 1:100 step-up to a 10000:1 multi-stage reductor; Table II: 59"),
    "J_r": (1e-6, 1e12, "a micro motor's rotor to a blocked one (a test bench holds the rotor with 1e12 kg.m2); "
                        "Table II: 0.70 kg.m2"),
    "I_max": (1e-3, 1e5, "1 mA to 100 kA; Table II: 75 A"),
    "U_max": (1e-3, 1e5, "1 mV to 100 kV; Table II: 42 V"),
    # Table II: LuGre friction
    "s0": (1e-3, 1e7, "bristle stiffness 4 decades or more around Table II's 15 N.m/rad"),
    "s1": (0.0, 1e5, "no to very heavy bristle damping; Table II: 0.1 N.m.s/rad"),
    "s2": (0.0, 1e4, "no to very heavy viscous friction; Table II: 4e-3 N.m.s/rad"),
    "F_c": (1e-6, 1e4, "Coulomb friction of a precision bearing to that of a large brake; Table II: 0.2 N.m"),
    "F_s": (1e-6, 1e4, "as F_c; Table II: 0.555 N.m"),
    "omega_s": (1e-4, 1e5, "Stribeck velocities 5 decades around Table II's 11.8 rad/s"),
    # Table III: controllers
    "P_a": (1e-3, 1e8, "controller gain 5 decades either side of Table III's 1500 N.m/rad"),
    "D_a": (1e-3, 1e6, "a lead-lag zero from 1 mrad/s to 1 Mrad/s (beyond any sample rate here)"),
    "L_a": (1e-3, 1e6, "as D_a"),
    "I_a": (0.0, 1e8, "no to a very fast integral action; Table III: 4.49"),
    "I_a_max": (1e-6, 1e6, "anti-windup limit 6 decades either side of Table III's 6 N.m"),
    "P_f": (1e-12, 1.0, "a gain up to 1 rad/N (1 N of force error turns the arm a radian); Table III: 2.6e-4"),
    "D_f": (1e-3, 1e6, "as D_a"),
    "L_f": (1e-3, 1e6, "as D_a"),
    "I_f": (0.0, 1e3, "no to a very fast integral action; Table III: 6.3e-3 rad/(N.s)"),
    "I_f_max": (1e-6, 2 * _PI, "up to one turn of the arm reference"),
    "gamma_max": (1e-6, _PI, _TURN),
    "gamma_start": (-_PI, _PI, _TURN),
    "dt_control": (1e-6, 1.0, "1 MHz (2000 times the current-loop bandwidth) to 1 Hz sampling"),
    "dt_max": (1e-7, 1.0, "the drive's finest useful substep (its bristle and current updates are exact for a "
                          "frozen speed) to 1 s"),
    "P_m": (1e-6, 1e6, "5 decades or more around the designed L omega_c / K = 7.9 V/(N.m)"),
    "I_m": (0.0, 1e9, "no to a very fast integral action; designed: R omega_c / K = 4084 V/(N.m.s)"),
    # quarter car and skyhook
    "m_s": (1.0, 1e5, "as m_l"),
    "m_u": (0.1, 1e4, "a 0.1 kg wheel to a 10 t axle"),
    "k_s": (0.0, 1e7, "no spring (the VGA carries the body) to 10 kN/mm, 500 times a car's road spring"),
    "c_s": (0.0, 1e6, "no damper to 400 times a car's 1.5 kN.s/m"),
    "k_t": (100.0, 1e8, "a soft balloon tyre's 0.1 N/mm to a steel wheel on rail, 100 kN/mm"),
    "c_t": (0.0, 1e6, "as c_s"),
    "dt_vehicle": (1e-6, 1.0, "1e-5 of the 11 Hz wheel-hop period to 1 s"),
    "c_sky": (0.0, 1e6, "as c_s"),
    "k_level": (0.0, 1e7, "as k_s"),
    "T_level": (0.0, 1e3, "unfiltered to a 1000 s filter"),
    "ki_level": (0.0, 1e7, "no to a very fast integral action; designed: 200 N/(m.s)"),
    "F_level_max": (0.0, 1e6, "no to a 1 MN levelling force"),
    # road
    "speed": (1e-3, 340.0, "1 mm/s to the speed of sound in air"),
    "Gd_n0": (0.0, 1.0, "no random profile to 60 times ISO 8608's roughest class H (16384e-6 m3)"),
    "road_length": _ROAD_LENGTH[1:],
    "road_seed": (0.0, 2.0 ** 53, "the whole numbers a double holds exactly"),
    "n_min": (1e-6, 10.0, "as n_max"),
    "n_max": _N_MAX[1:],
    "waviness": (-10.0, 10.0, "ISO 8608 uses 2, measured roads lie between 1.5 and 3.5"),
    "event_x0": (-1e6, 1e6, "a bump anywhere within 1000 km of the start"),
    "event_length": (1e-3, 1e3, "a 1 mm step to a 1 km swell"),
    "event_height": (-1.0, 1.0, "a bump or a pothole of up to 1 m, half the z_r input range"),
    "road_delay": (0.0, 1e4, "a rear wheel's delay, wheelbase / speed: a 10 m wheelbase at 1 mm/s"),
    # full car
    "m_body": (1.0, 1e6, "a 1 kg model to a 1000 t vehicle"),
    "I_xx": (1e-3, 1e8, "radii of gyration from millimetres to tens of metres at the m_body range"),
    "I_yy": (1e-3, 1e8, "as I_xx"),
    "a_f": (1e-3, 50.0, "a wheelbase of up to 100 m between the axles"),
    "b_r": (1e-3, 50.0, "as a_f"),
    "t_f": (1e-2, 20.0, "a track from 1 cm (a model) to 20 m"),
    "t_r": (1e-2, 20.0, "as t_f"),
    "h_cg": (0.0, 10.0, "a centre of gravity on the ground to 10 m above it"),
    "h_rc_f": (-0.2, 0.5, "a roll centre up to 0.2 m below the ground (some swing-axle and strut layouts) to "
                          "0.5 m above it; it must also lie below h_cg (checked with h_cg)"),
    "h_rc_r": (-0.2, 0.5, "as h_rc_f"),
    "h_pc": (-0.2, 0.5, "as h_rc_f: pro-dive below the ground to over 90 % anti-dive at the default h_cg"),
    "MR": (0.2, 2.0, "an actuator moving from a fifth to twice the wheel travel; outside that a corner is "
                     "not a suspension mounting"),
    "k_arb_f": (0.0, 1e7, "as k_s"),
    "k_arb_r": (0.0, 1e7, "as k_s"),
    "x_seat": (-50.0, 50.0, "a seat anywhere along a body of up to 100 m"),
    "y_seat": (-10.0, 10.0, "a seat anywhere across a body of up to 20 m"),
    "k_att": (0.0, 1e7, "as k_s"),
    "ki_att": (0.0, 1e8, "no to a very fast integral action; designed: 40 kN/(m.s)"),
    "F_att_max": (0.0, 1e6, "as F_level_max"),
    "k_ff": (0.0, 10.0, "none to ten times the load transfer"),
    "roll_split_f": (0.0, 1.0, "a share: all at the rear to all at the front"),
    "f_act_ride": (0.1, 1e4, "a 0.1 Hz to a 10 kHz force loop"),
    "rho_ride": (1e-9, 1e6, "a force nearly free to a force so dear that the law is the passive car's"),
    "w_s_ride": (0.0, 1e6, "no travel weight to one that holds the body on the wheels"),
    "w_t_ride": (0.0, 1e6, "as w_s_ride, for the tyre load"),
    "r_s_rear_ride": (0.0, 1e3, "no weight on the rear travels to a thousand times the front's"),
    "speed_ride": (0.1, 100.0, "walking pace to 360 km/h"),
    # electromagnetic actuator
    "K_em": (1e-3, 1e4, "force constants 5 decades or more around the estimated 100 N/A"),
    "R_em": (1e-4, 1e3, "as R"),
    "L_em": (1e-7, 10.0, "as L"),
    "I_max_em": (1e-3, 1e5, "as I_max"),
    "U_max_em": (1e-3, 1e5, "as U_max"),
    "P_em": (1e-6, 1e6, "5 decades or more around the designed L_em omega_c = 12.6 V/A"),
    "I_em": (0.0, 1e9, "no to a very fast integral action; designed: R_em omega_c = 1257 V/(A.s)"),
    "dt_em": (1e-6, 1.0, "1 MHz (omega_c dt_em = 0.0013) to 1 Hz sampling"),
    # drive and DC bus
    "U_bus": (1.0, 1e4, "a 1 V bench supply to a 10 kV traction bus; 12, 48 and 400-800 V are the car buses"),
    "R_on": (0.0, 10.0, "an ideal switch to a 10 Ohm one; power MOSFETs of 40-100 V have 0.5-10 mOhm"),
    "t_sw": (0.0, 1e-4, "ideal switching to 100 us (a slow IGBT at 1 kHz); MOSFET drives switch in 20-500 ns"),
    "f_sw": (0.0, 1e6, "no PWM (a linear amplifier's losses are not modelled) to 1 MHz (GaN)"),
    "R_series": (0.0, 10.0, "no series resistance to 10 Ohm, as R_on; shunt, board and cable are 2-10 mOhm"),
    "P_idle": (0.0, 1e3, "no idle loss to 1 kW, far above a drive's controller and gate supply (about 1 W)"),
    "I_bus_max": (1e-3, 1e5, "as I_max"),
    "F_hold": (0.0, 1e5, "no band (the hold never engages) to the actuator's whole force"),
    "dF_ref_hold": (0.0, 1e9, "a held reference only to any rate (the hold engages at every small error)"),
    "gamma_dot_hold": (0.0, 100.0, "a strictly still arm to 100 rad/s, beyond the arm's fastest motion"),
}

PARAMETERS = {name: ParameterInfo(**{**info.__dict__, "limits": RANGES[name]}) for name, info in PARAMETERS.items()}

#: parameter name -> the module that declared it (this one for the tables above)
DECLARED_IN: dict[str, str] = dict.fromkeys(PARAMETERS, __name__)
_RULES = (POSITIVE, NONNEGATIVE, ANY)


def declare_parameter(name: str, value: float, unit: str, description: str, source: str, limits: tuple,
                      rule=POSITIVE) -> ParameterInfo:
    """Declare a new parameter where it is used (a new FMU's physics or slave module, at module level):
    it joins :data:`PARAMETERS` and :data:`RANGES` as if it were written in the tables above.

    ``limits`` is its physical range ``(min, max, reason)``; ``rule`` as for the tables (:data:`POSITIVE`,
    :data:`NONNEGATIVE`, :data:`ANY`, :func:`at_least`, :func:`within`). Declaring the same parameter
    again, identically (a module imported twice), changes nothing. The unit must be one of
    :data:`vga_fmu.fmi.units.BASE_UNITS` (the build says so otherwise).

    Raises
    ------
    ValueError
        naming the parameter: a name declared before with another value, unit, description, source,
        rule or range (and where), or a declaration that is not complete and consistent.
    """
    where = sys._getframe(1).f_globals.get("__name__", "?")
    what = f"parameter {name!r} declared in {where}"
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"{what}: the name must be an identifier")
    for field, text in (("unit", unit), ("description", description), ("source", source)):
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"{what}: its {field} must be a non-empty string")
    if not (rule in _RULES or isinstance(rule, tuple) and rule[:1] in (("min",), ("range",))):
        raise ValueError(f"{what}: unknown rule {rule!r} (POSITIVE, NONNEGATIVE, ANY, at_least(), within())")
    try:
        lo, hi, why = limits
        lo, hi, v = float(lo), float(hi), float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: value must be a number and limits (min, max, reason)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and lo <= v <= hi):
        raise ValueError(f"{what}: its range [{lo:g}, {hi:g}] must be finite, min < max, and hold its "
                         f"value {v:g}")
    if not isinstance(why, str) or not why.strip():
        raise ValueError(f"{what}: its range needs a reason (min, max, reason)")
    info = ParameterInfo(name, v, unit, description, source, rule, (lo, hi, why))
    old = PARAMETERS.get(name)
    if old is not None:
        if old == info:
            return old
        differ = [f"{f.name} {getattr(info, f.name)!r} (here) vs {getattr(old, f.name)!r}"
                  for f in fields(ParameterInfo) if getattr(info, f.name) != getattr(old, f.name)]
        raise ValueError(f"{what} clashes with the one of {DECLARED_IN.get(name, '?')}: "
                         + "; ".join(differ) + " (one name, one meaning: rename it or use that one)")
    PARAMETERS[name] = info
    RANGES[name] = info.limits
    DECLARED_IN[name] = where
    try:
        check(name, v)  # the default satisfies its rule
    except ValueError as e:
        del PARAMETERS[name], RANGES[name], DECLARED_IN[name]
        raise ValueError(f"{what}: {e}") from None
    return info


def default(name: str) -> float:
    """Default value of parameter ``name`` (SI)."""
    return PARAMETERS[name].value


def check(name: str, value) -> float:
    """Return ``value`` as float if it satisfies the rule of parameter ``name``.

    Raises
    ------
    ValueError
        naming the parameter, the value and the rule it breaks.
    """
    info = PARAMETERS.get(name)
    rule = info.rule if info else ANY
    unit = f" {info.unit}" if info else ""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"parameter {name} = {value!r}: must be a number") from None
    if not math.isfinite(v):
        raise ValueError(f"parameter {name} = {v}: must be finite")
    if rule == POSITIVE and not v > 0.0:
        raise ValueError(f"parameter {name} = {v}{unit}: must be positive (> 0)")
    if rule == NONNEGATIVE and not v >= 0.0:
        raise ValueError(f"parameter {name} = {v}{unit}: must be non-negative (>= 0)")
    if isinstance(rule, tuple):
        if rule[0] == "min" and not v >= rule[1]:
            raise ValueError(f"parameter {name} = {v}{unit}: must be at least {rule[1]:g}{unit} ({rule[2]})")
        if rule[0] == "range" and not rule[1] <= v <= rule[2]:
            raise ValueError(f"parameter {name} = {v}{unit}: must be within [{rule[1]:g}, {rule[2]:g}]{unit} "
                             f"({rule[3]})")
    if info is not None and info.limits is not None and not info.limits[0] <= v <= info.limits[1]:
        lo, hi, why = info.limits
        raise ValueError(f"parameter {name} = {v:g}{unit}: outside its physical range [{lo:g}, {hi:g}]{unit} "
                         f"({why})")
    return v


def substep_count(h: float, dt: float, what: str = "dt") -> int:
    """The fewest equal substeps of a step ``h`` that are at most ``dt`` long.

    Raises
    ------
    ValueError
        when that is more than :data:`MAX_SUBSTEPS` (the step is refused, not run).
    """
    n = max(1, math.ceil(h / dt - 1e-9))
    if n > MAX_SUBSTEPS:
        raise ValueError(f"a step of {h:g} s needs {n:g} substeps of at most {what} = {dt:g} s: more than "
                         f"the {MAX_SUBSTEPS} allowed in one step (take shorter steps or a larger {what})")
    return n


class ParameterGroup:
    """Shared validation for the frozen parameter dataclasses below."""

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, check(f.name, getattr(self, f.name)))
        self._check_relations()

    def _check_relations(self):
        pass

    def replace(self, **changes):
        """A copy with ``changes`` applied (validated again)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        unknown = set(changes) - set(values)
        if unknown:
            raise ValueError(f"unknown parameter(s) for {type(self).__name__}: {', '.join(sorted(unknown))}")
        values.update(changes)
        return type(self)(**values)

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class Geometry(ParameterGroup):
    """Actuator geometry, spring and nominal load (Table I)."""

    c_a: float = default("c_a")
    m_l: float = default("m_l")
    g: float = default("g")
    h0: float = default("h0")
    l: float = default("l")
    l_a: float = default("l_a")
    l_b: float = default("l_b")

    def _check_relations(self):
        if self.l_a >= self.l:
            raise ValueError(
                f"parameter l_a = {self.l_a} m: must be smaller than the wishbone length l = {self.l} m"
            )

    @cached_property
    def l_s0(self) -> float:
        """String length at alpha = 0, eq. (5): l_s0 = sqrt(h0^2 + l_b^2) [m]."""
        return math.sqrt(self.h0 * self.h0 + self.l_b * self.l_b)

    @cached_property
    def F_s0(self) -> float:
        """Spring pre-tension from the nominal load, eq. (15) [N].

        F_s0 = m_l g l l_s0 / (l_a h0), so that F_act = m_l g at alpha = gamma = 0.
        """
        return self.m_l * self.g * self.l * self.l_s0 / (self.l_a * self.h0)


@dataclass(frozen=True)
class Motor(ParameterGroup):
    """DC motor, reductor and arm inertia (Table II, (13), (14), (17)-(20))."""

    K: float = default("K")
    R: float = default("R")
    L: float = default("L")
    i: float = default("i")
    J_r: float = default("J_r")
    I_max: float = default("I_max")
    U_max: float = default("U_max")

    @property
    def omega_m_max(self) -> float:
        """Largest motor speed the voltage limit allows, U_max / K [rad/s] (25)."""
        return self.U_max / self.K


@dataclass(frozen=True)
class Friction(ParameterGroup):
    """LuGre friction parameters of motor and reductor (Table II, (21)-(23))."""

    s0: float = default("s0")
    s1: float = default("s1")
    s2: float = default("s2")
    F_c: float = default("F_c")
    F_s: float = default("F_s")
    omega_s: float = default("omega_s")


@dataclass(frozen=True)
class CurrentControl(ParameterGroup):
    """Current (moment) PI controller with R feed-forward (26)-(29)."""

    P_m: float = default("P_m")
    I_m: float = default("I_m")
    R: float = default("R")
    K: float = default("K")
    U_max: float = default("U_max")
    I_max: float = default("I_max")

    @property
    def bandwidth(self) -> float:
        """Closed-loop current bandwidth omega_c [rad/s] of the design.

        With the pole-zero cancellation I_m / P_m = R / L the open loop of
        Fig. 8 is omega_c / s with omega_c = I_m K / R.
        """
        return self.I_m * self.K / self.R


@dataclass(frozen=True)
class AngleControl(ParameterGroup):
    """Angle lead-lag controller with integral action and anti-windup (30)."""

    P_a: float = default("P_a")
    D_a: float = default("D_a")
    L_a: float = default("L_a")
    I_a: float = default("I_a")
    I_a_max: float = default("I_a_max")


@dataclass(frozen=True)
class ForceControl(ParameterGroup):
    """Force feed-forward (32), feedback (33) and bound (34)."""

    P_f: float = default("P_f")
    D_f: float = default("D_f")
    L_f: float = default("L_f")
    I_f: float = default("I_f")
    I_f_max: float = default("I_f_max")
    gamma_max: float = default("gamma_max")


@dataclass(frozen=True)
class Bus(ParameterGroup):
    """The drive between an actuator's terminals and the DC bus: H-bridge losses (B1), bus current limit."""

    U_bus: float = default("U_bus")
    R_on: float = default("R_on")
    R_series: float = default("R_series")
    t_sw: float = default("t_sw")
    f_sw: float = default("f_sw")
    P_idle: float = default("P_idle")
    I_bus_max: float = default("I_bus_max")


@dataclass(frozen=True)
class Hold(ParameterGroup):
    """The VGA's hold (H1): force band, steady-reference rate and resting arm speed."""

    F_hold: float = default("F_hold")
    dF_ref_hold: float = default("dF_ref_hold")
    gamma_dot_hold: float = default("gamma_dot_hold")


def group_fields(group) -> tuple[str, ...]:
    """Parameter names of a group class, in declaration order."""
    return tuple(f.name for f in fields(group))
