"""The drive between an actuator's terminals and the vehicle's DC bus (docs/full-vehicle.md, "Bus power").

An actuator's terminal power U I (``P_elec``) is what its winding takes; the
vehicle pays what the drive takes from the bus. The drive is an H-bridge fed
from the bus voltage U_bus (48 V by default), pulse-width modulated at f_sw;
two of its four switches conduct at any time. Its losses:

    P_loss = P_idle + (2 R_on + R_series) I^2 + U_bus f_sw t_sw |I|             (B1)

(conduction in the two conducting switches and in the series resistance of the
winding current's path outside the winding: current shunt, board and the cable
to the actuator; hard switching, the overlap of U_bus and |I| for t_sw per PWM
period; the idle loss of controller, gate driver, current sensing, CAN and the
drive's own supply while the drive is enabled). The bus supplies the terminal power plus
the losses,

    P_bus,gross = U I + P_loss                                                  (B2)

and a **regenerative** drive returns a negative P_bus,gross to the bus; a
**non-regenerative** one cannot, it dissipates it in a brake resistor:

    P_bus = P_bus,gross (regenerative),  max(P_bus,gross, 0) (not); P_dump = P_bus - P_bus,gross   (B3)

The bus current I_bus = P_bus / U_bus is compared with the drive's limit
I_bus_max; the time above it is counted (reported, not enforced: the
actuator's own current and voltage limits act at the terminals)     (B4).

At full duty the bridge puts the bus voltage, less the drop over the conducting
switches and the series resistance, across the winding:

    |U| <= U_bus - (2 R_on + R_series) |I|                                      (B5)

(the terminal voltage a drive without a boost stage can give; the
EM actuator's current loop saturates there, :mod:`vga_fmu.vehicle.em_actuator`).

Discretisation: per sample h of the actuator's electrical model, with the
terminal energy E_term of that sample (the actuator's own integral of U I) and
the winding current I0, I1 at its ends, the losses (B1) by the trapezoidal rule
in I^2 and |I|, and (B3) on the sample's mean. Losses are the same in motoring
and generating (the bridge conducts and switches either way). Values and their
sources: :data:`vga_fmu.parameters.PARAMETERS` (U_bus .. I_bus_max).
Standard library only (bundled in FMUs; compiled with ``converter.pxd``).
"""

from __future__ import annotations

from .parameters import Bus


class Converter:
    """(B1)-(B4) for one drive, accumulating the bus energy of its samples.

    Parameters
    ----------
    p : Bus
        Bus voltage, switch on-resistance, series resistance, switching time and frequency, idle
        loss and bus current limit (defaults: :class:`vga_fmu.parameters.Bus`).
    regenerative : bool
        True: a negative P_bus,gross is returned to the bus; False: it is dissipated (E_dump).

    State: E_bus (energy taken from the bus [J]), E_loss (the drive's losses (B1) [J]), E_dump
    (energy dissipated instead of regenerated [J]) and t_over (time with |I_bus| > I_bus_max [s]).
    """

    def __init__(self, p: Bus | None = None, regenerative: bool = True):
        self.p = p if p is not None else Bus()
        p = self.p
        self.regenerative = bool(regenerative)
        self._U = p.U_bus
        self._R2 = 2.0 * p.R_on + p.R_series
        self._c_sw = p.U_bus * p.f_sw * p.t_sw
        self._P0 = p.P_idle
        self._P_max = p.U_bus * p.I_bus_max
        self.E_bus = self.E_loss = self.E_dump = self.t_over = 0.0

    def get_state(self) -> list[float]:
        return [self.E_bus, self.E_loss, self.E_dump, self.t_over]

    def set_state(self, s) -> None:
        self.E_bus, self.E_loss, self.E_dump, self.t_over = (float(v) for v in s)

    def U_limit(self, I: float) -> float:
        """The largest terminal voltage (B5) the bridge gives at the winding current I [V]."""
        return self._U - self._R2 * abs(I)

    def loss_power(self, I: float) -> float:
        """The drive's loss (B1) at the winding current I [W]."""
        return self._P0 + self._R2 * I * I + self._c_sw * abs(I)

    def bus_power(self, P_elec: float, I: float) -> float:
        """P_bus of (B2)-(B3) for the terminal power P_elec [W] at the current I [A] (instantaneous)."""
        P = P_elec + self.loss_power(I)
        return P if (P >= 0.0 or self.regenerative) else 0.0

    def sample(self, E_term: float, I0: float, I1: float, h: float) -> None:
        """Account one sample of length h [s]: terminal energy E_term [J], current I0 -> I1 [A]."""
        loss = h * (self._P0 + 0.5 * self._R2 * (I0 * I0 + I1 * I1) + 0.5 * self._c_sw * (abs(I0) + abs(I1)))
        E = E_term + loss
        self.E_loss += loss
        if E < 0.0 and not self.regenerative:
            self.E_dump -= E
            E = 0.0
        self.E_bus += E
        if E > self._P_max * h or E < -self._P_max * h:
            self.t_over += h
