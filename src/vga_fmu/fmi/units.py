"""Units and descriptions of the FMU interface signals, in one table.

``SIGNALS`` holds every input/output name used by the FMUs with its SI unit and
description; parameters take theirs from :data:`vga_fmu.parameters.PARAMETERS`.
``BASE_UNITS`` gives each unit's SI base-unit exponents for the model
description's UnitDefinitions; ``INPUT_RANGES`` the physical range of every
input with its reason. A new FMU's signals and units are declared where they are used, in its slave
module (:func:`declare_signal`, :func:`declare_unit`): they join the same tables, and a name declared
twice with another meaning is refused. Standard library only.
"""

from __future__ import annotations

import math
import sys

SIGNALS: dict[str, tuple[str, str]] = {
    "alpha": ("rad", "Wishbone angle, imposed by the vehicle"),
    "gamma": ("rad", "Arm angle"),
    "gamma_dot": ("rad/s", "Arm angular speed"),
    "gamma_ref": ("rad", "Arm angle reference, eqs. (32)-(34)"),
    "omega_m": ("rad/s", "Motor speed i*gamma_dot, eq. (13)"),
    "omega_imposed": ("rad/s", "Imposed motor speed, used only when speed_imposed is true (Fig. 6 test bench)"),
    "F_act": ("N", "Actuator force at the wishbone end, eq. (11)"),
    "F_ref": ("N", "Actuator force reference"),
    "M_d": ("N.m", "Disturbance moment of the spring on the arm, eq. (12)"),
    "M_ref": ("N.m", "Motor-shaft moment reference, eq. (29)"),
    "M_rel": ("N.m", "Realised motor moment K*I, eq. (20)"),
    "M_fric": ("N.m", "LuGre friction moment on the motor shaft, eq. (21)"),
    "l_s": ("m", "String length |r_string|, eqs. (4), (6)"),
    "F_spring": ("N", "Spring (string) force F_s0 + c_a*(l_s - l_s0), eq. (3)"),
    "c_eff": ("N/m", "Effective actuator stiffness -dF_act/d(l sin alpha), Fig. 4"),
    "U": ("V", "Motor terminal voltage"),
    "I": ("A", "Motor current"),
    "I_ref": ("A", "Motor current reference M_ref/K bounded to +-I_max, eq. (29)"),
    "P_elec": ("W", "Electrical power U*I taken by the motor"),
    "E_elec": ("J", "Electrical energy, integral of P_elec"),
    # vehicle integration: quarter car and skyhook, docs/vehicle-integration.md
    "z_r": ("m", "Road height under the tyre, up positive"),
    "z_s": ("m", "Body (sprung mass) displacement from the design position, up positive"),
    "z_u": ("m", "Wheel (unsprung mass) displacement from the design position, up positive"),
    "v_s": ("m/s", "Body (sprung mass) vertical velocity, up positive"),
    "a_s": ("m/s2", "Body (sprung mass) vertical acceleration, up positive"),
    "travel": ("m", "Suspension travel z_s - z_u from the design position, extension positive"),
    "tyre_deflection": ("m", "Dynamic tyre deflection z_r - z_u (compression positive, static part excluded)"),
    "F_tyre_dyn": ("N", "Dynamic tyre load k_t*(z_r - z_u) + c_t*(dz_r - dz_u) (static load excluded)"),
    # full vehicle: FullCar, the full-car controller and the electromagnetic baseline,
    # docs/full-vehicle.md; corners FL, FR, RL, RR (front/rear, left/right)
    "a_x": ("m/s2", "Longitudinal acceleration of the manoeuvre (forward positive: braking is negative)"),
    "a_y": ("m/s2", "Lateral acceleration of the manoeuvre (to the left positive: a left turn)"),
    "z": ("m", "Body heave at the centre of gravity from the design position, up positive"),
    "v_z": ("m/s", "Body heave velocity at the centre of gravity, up positive"),
    "a_z": ("m/s2", "Body heave acceleration at the centre of gravity, up positive"),
    "a_seat": ("m/s2", "Vertical body acceleration at the driver's seat (x_seat, y_seat), up positive"),
    "roll": ("rad", "Body roll angle, positive left side up (ISO 8855)"),
    "roll_rate": ("rad/s", "Body roll rate, positive left side rising"),
    "pitch": ("rad", "Body pitch angle, positive nose down (ISO 8855)"),
    "pitch_rate": ("rad/s", "Body pitch rate, positive nose going down"),
    "travel_rate": ("m/s", "Suspension travel rate (extension positive), what the back EMF sees"),
    # bus power and energy audit (vga_fmu.converter (B1)-(B4); docs/full-vehicle.md, "Bus power",
    # "Energy audit"): integrals since the start unless stated
    "P_bus": ("W", "Power taken from the DC bus by the actuator's drive (terminal power plus drive losses, "
                   "(B2)-(B3); negative: regenerated), mean over the last communication step (the increase "
                   "of E_bus over it divided by its length; 0 before the first step)"),
    "E_bus": ("J", "Energy taken from the DC bus, integral of P_bus (B3)"),
    "I_bus": ("A", "Bus current P_bus/U_bus, mean over the last communication step (B4)"),
    "E_drive": ("J", "Losses of the drive between terminals and bus, integral of (B1)"),
    "E_dump": ("J", "Energy a non-regenerative drive dissipates instead of returning it to the bus (B3)"),
    "E_cu": ("J", "Copper loss of the winding, integral of R*I^2"),
    "E_fric": ("J", "Friction loss of motor and reductor, integral of M_fric*omega_m, eq. (21)"),
    "E_kin": ("J", "Kinetic energy of motor, reductor and arm J_r*gamma_dot^2/2 now"),
    "E_mag": ("J", "Magnetic energy of the winding L*I^2/2 now"),
    "E_spring": ("J", "Potential energy V of the actuator's spring now, eq. (3)"),
    "W_mech": ("J", "Mechanical work done on the suspension, integral of F*d(travel) (negative: taken from "
                    "it)"),
    "t_bus_over": ("s", "Time with the bus current above I_bus_max (B4)"),
    "F_min": ("N", "Least force the actuator can reach at the present alpha: F_act at gamma = -gamma_max, "
                   "eq. (11), the working range of Fig. 7"),
    "F_max": ("N", "Largest force the actuator can reach at the present alpha: F_act at gamma = gamma_max, "
                   "eq. (11), the working range of Fig. 7"),
    "saturated": ("1", "1 while the actuator cannot follow F_ref (F_ref outside [F_min, F_max], or the arm "
                       "at its end stop gamma = +-gamma_max), else 0"),
}
for _c, _where in (("FL", "front left"), ("FR", "front right"), ("RL", "rear left"), ("RR", "rear right")):
    SIGNALS.update({
        f"F_act_{_c}": ("N", f"Actuator force at the {_where} wheel (F_nom = m_l g at the design position)"),
        f"F_ref_{_c}": ("N", f"Actuator force reference of the {_where} corner"),
        f"z_r_{_c}": ("m", f"Road height under the {_where} tyre, up positive"),
        f"alpha_{_c}": ("rad", f"Wishbone angle of the {_where} VGA, asin(travel / l)"),
        f"travel_{_c}": ("m", f"Suspension travel of the {_where} corner from the design position, "
                              "extension positive"),
        f"travel_rate_{_c}": ("m/s", f"Suspension travel rate of the {_where} corner, extension positive"),
        f"F_tyre_dyn_{_c}": ("N", f"Dynamic tyre load of the {_where} wheel (static load excluded)"),
    })

_PI = math.pi

#: The physical range of every FMU input (declared as min/max in the model description; an input
#: outside it is refused like a NaN: logged at error level, the next fmi2DoStep refused, the state
#: kept; docs/model.md, "FMU semantics"). One range per signal, whichever FMU takes it; each well
#: beyond what the actuator, the car and the roads of this project reach (numbers at the defaults of
#: Tables I-III), and well inside what the arithmetic keeps finite. name -> (min, max, reason).
INPUT_RANGES: dict[str, tuple[float, float, str]] = {
    "alpha": (-_PI / 4, _PI / 4, "the geometry of Table I is meant for a wishbone swinging about +-15 deg; "
                                 "+-45 deg is three times that (docs/model.md, section 7)"),
    "gamma": (-_PI, _PI, "every arm position once: the kinematics (4)-(12) repeat after a full turn, and the "
                         "force controller keeps the reference within gamma_max = pi/2 (34)"),
    "gamma_ref": (-_PI, _PI, "as gamma: the force controller bounds it to +-gamma_max = pi/2 (34)"),
    "F_act": (-1e5, 1e5, "15 times the largest magnitude of F_act over the alpha and gamma ranges, 6.7 kN "
                         "(room for a heavier load or a stiffer spring)"),
    "F_ref": (-1e5, 1e5, "as F_act"),
    "M_d": (-5e3, 5e3, "20 times the largest magnitude of M_d over the alpha and gamma ranges, 250 N.m"),
    "M_ref": (-1e6, 1e6, "5 times the largest output of the angle controller for inputs in their ranges "
                         "(high-frequency gain P_a L_a/D_a = 3.1e4 N.m/rad times an error of 2 pi, 2e5 N.m); "
                         "the current controller bounds M_ref/K to +-I_max (29)"),
    "U": (-420.0, 420.0, "10 times the voltage limit U_max = 42 V of Table II (the current controller "
                         "never gives more than U_max)"),
    "I": (-1e4, 1e4, "3 times the stall current at the U range, 420 V / R = 3.2 kA (30 times that at "
                     "U_max, 323 A)"),
    "omega_imposed": (-4200.0, 4200.0, "10 times the voltage-limited motor speed U_max/K = 420 rad/s "
                                       "(Fig. 6 spans +-1500 rpm, 157 rad/s)"),
    "z_r": (-2.0, 2.0, "4 times the largest height (4 sigma, 0.5 m) of the roughest ISO 8608 class, H; "
                       "the speed hump of the bump scenario is 0.075 m"),
    "v_s": (-50.0, 50.0, "the vertical speed of a 127 m fall: far above any ride motion over a road in the "
                         "z_r range"),
    "travel": (-1.0, 1.0, "over 6 times the wishbone length l = 0.15 m, beyond which the quarter car's "
                          "alpha = asin(travel / l) is bounded (V1)"),
}


def input_range(name: str) -> tuple[float, float]:
    """(min, max) of input ``name`` from :data:`INPUT_RANGES`."""
    lo, hi, _ = INPUT_RANGES[name]
    return lo, hi


# exponents of (kg, m, s, A, rad)
_E = ("kg", "m", "s", "A", "rad")
BASE_UNITS: dict[str, tuple[int, int, int, int, int]] = {
    "1": (0, 0, 0, 0, 0),
    "rad": (0, 0, 0, 0, 1),
    "rad/s": (0, 0, -1, 0, 1),
    "s": (0, 0, 1, 0, 0),
    "Hz": (0, 0, -1, 0, 0),
    "m": (0, 1, 0, 0, 0),
    "kg": (1, 0, 0, 0, 0),
    "m/s2": (0, 1, -2, 0, 0),
    "N": (1, 1, -2, 0, 0),
    "N/m": (1, 0, -2, 0, 0),
    "N.m": (1, 2, -2, 0, 0),
    "kg.m2": (1, 2, 0, 0, 0),
    "N.m/rad": (1, 2, -2, 0, -1),
    "N.m.s/rad": (1, 2, -1, 0, -1),
    "N.m/(rad.s)": (1, 2, -3, 0, -1),
    "V": (1, 2, -3, -1, 0),
    "A": (0, 0, 0, 1, 0),
    "W": (1, 2, -3, 0, 0),
    "J": (1, 2, -2, 0, 0),
    "Ohm": (1, 2, -3, -2, 0),
    "H": (1, 2, -2, -2, 0),
    "V.s/rad": (1, 2, -2, -1, -1),
    "V/(N.m)": (0, 0, -1, -1, 0),
    "V/(N.m.s)": (0, 0, -2, -1, 0),
    "rad/N": (-1, -1, 2, 0, 1),
    "rad/(N.s)": (-1, -1, 1, 0, 1),
    "m/s": (0, 1, -1, 0, 0),
    "N.s/m": (1, 0, -1, 0, 0),
    "N/s": (1, 1, -3, 0, 0),
    "N/(m.s)": (1, 0, -3, 0, 0),
    # road inputs (RoadProfile): ISO 8608 PSD Gd(n0) in m^3, spatial frequencies in cycles/m
    "m3": (0, 3, 0, 0, 0),
    "1/m": (0, -1, 0, 0, 0),
    # full vehicle and the electromagnetic baseline
    "N/A": (1, 1, -2, -1, 0),
    "V/A": (1, 2, -3, -2, 0),
    "V/(A.s)": (1, 2, -4, -2, 0),
}


def base_unit_attributes(unit: str) -> dict[str, str]:
    """The BaseUnit attributes (non-zero exponents) of ``unit``."""
    return {k: str(e) for k, e in zip(_E, BASE_UNITS[unit]) if e}


#: signal name -> the module that declared it (this one for the tables above)
DECLARED_IN: dict[str, str] = dict.fromkeys(SIGNALS, __name__)


def _caller() -> str:
    return sys._getframe(2).f_globals.get("__name__", "?")


def declare_unit(unit: str, exponents) -> None:
    """Declare a new unit where it is used (a new FMU's slave module, at module level): its SI base
    exponents of (kg, m, s, A, rad) join :data:`BASE_UNITS`. The same declaration again changes nothing.

    Raises
    ------
    ValueError
        naming the unit: a unit known with other exponents, or exponents that are not five integers.
    """
    where = _caller()
    try:
        exps = tuple(int(e) for e in exponents)
        ok = len(exps) == len(_E) and all(e == x for e, x in zip(exps, exponents))
    except (TypeError, ValueError):
        ok = False
    if not isinstance(unit, str) or not unit.strip() or not ok:
        raise ValueError(f"unit {unit!r} declared in {where}: needs a name and five integer exponents of "
                         f"({', '.join(_E)})")
    old = BASE_UNITS.get(unit)
    if old is not None and old != exps:
        raise ValueError(f"unit {unit!r} declared in {where} with exponents {exps} clashes with the known "
                         f"{old} of ({', '.join(_E)})")
    BASE_UNITS[unit] = exps


def declare_signal(name: str, unit: str, description: str, input_range: tuple | None = None) -> None:
    """Declare a new input or output name where it is used (a new FMU's slave module, at module level):
    its unit and description join :data:`SIGNALS`, and ``input_range`` ``(min, max, reason)``, which
    every input needs, :data:`INPUT_RANGES`, as if they were written in the tables above. The same
    declaration again (a module imported twice) changes nothing; a signal of another FMU with another
    description for this FMU is ``DESCRIPTIONS`` of the slave, not a new declaration.

    Raises
    ------
    ValueError
        naming the signal: a name known with another unit, description or range (and where), a unit
        without base exponents (:func:`declare_unit` first), or an incomplete declaration.
    """
    where = _caller()
    what = f"signal {name!r} declared in {where}"
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"{what}: the name must be an identifier")
    if not isinstance(description, str) or not description.strip():
        raise ValueError(f"{what}: its description must be a non-empty string")
    if unit not in BASE_UNITS:
        raise ValueError(f"{what}: unit {unit!r} has no SI base exponents in vga_fmu.fmi.units.BASE_UNITS "
                         "(declare it with declare_unit first)")
    rng = None
    if input_range is not None:
        try:
            lo, hi, why = input_range
            lo, hi = float(lo), float(hi)
        except (TypeError, ValueError):
            raise ValueError(f"{what}: input_range must be (min, max, reason)") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi) or not isinstance(why, str) or not why.strip():
            raise ValueError(f"{what}: its input range [{lo:g}, {hi:g}] must be finite with min < max, and "
                             "have a reason")
        rng = (lo, hi, why)
    old, old_rng = SIGNALS.get(name), INPUT_RANGES.get(name)
    if old is not None:
        differ = [f"{k} {a!r} (here) vs {b!r}" for k, a, b in
                  (("unit", unit, old[0]), ("description", description, old[1]), ("input range", rng, old_rng))
                  if a != b]
        if differ:
            raise ValueError(f"{what} clashes with the one of {DECLARED_IN.get(name, '?')}: " + "; ".join(differ)
                             + " (one name, one meaning: rename it, or use that one and give this FMU's "
                               "description in the slave's DESCRIPTIONS)")
        return
    SIGNALS[name] = (unit, description)
    if rng is not None:
        INPUT_RANGES[name] = rng
    DECLARED_IN[name] = where
