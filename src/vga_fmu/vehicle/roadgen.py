"""The road generator: road height under the tyre at any time, from a few parameters.

One generator for every place a road is needed: the master's road
signals (:mod:`vga_fmu.cosim.signals`, evaluated on the whole grid by numpy in
:mod:`vga_fmu.vehicle.road`), the ``RoadProfile`` FMU that an SSP export hands to a
third-party master (this module, per sample, standard library only) and the
long grid profiles of :func:`vga_fmu.vehicle.road.iso8608_profile`. All evaluate the
same table of harmonics, so the same parameters give the same road (to
rounding, about 1e-17 m) everywhere.

ISO 8608 random road (R2 of :mod:`vga_fmu.vehicle.road`): harmonic superposition on the
frequencies n_k = k / L of a record of length L,

    z(x) = sum_k a_k cos(2 pi n_k x + phi_k),  a_k = sqrt(2 Gd(n_k) / L),     (G1)

over the k with n_min <= k / L <= n_max, Gd(n) = Gd(n0) (n / n0)^-w. The
phases phi_k = 2 pi u_k come from ``random.Random(seed)``: u_1, u_2, ... in the
order of k from k = 1 (so a narrower band keeps the phases of the wider one).
Python guarantees that ``random()`` gives the same sequence for the same
integer seed on every version, so the FMU makes the same road on any host
interpreter. The profile is periodic in L with zero mean; a sample costs one
cosine per harmonic (L (n_max - n_min) of them: 626 for 222 m, 10 s at 80 km/h).

Road events: a raised-cosine bump of height h over [x0, x0 + length]
(a pothole is a negative height),

    z(x) = h (1 - cos(2 pi (x - x0) / length)) / 2,  zero outside,            (G2)

continuous with its slope.

Time signal at the constant speed V (:class:`RoadSource`):

    z_r(t) = z(V t) - z(0) + z_event(V t)                                      (G3)

A delay d (a rear wheel following the front one: d = wheelbase / V) gives the
same road later, flat (0) before it reached the start:

    z_r,d(t) = z_r(t - d) for t >= d, 0 before                                 (G4)

The random part is shifted by its value at the start, so that the car starts
at rest in its equilibrium (z_r(0) = 0 for an event that starts after x = 0);
the shift changes no spectrum. Standard library only (bundled in the
RoadProfile FMU).
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from ..parameters import ParameterGroup as _Group, default

#: ISO 8608 reference spatial frequency [cycles/m]
N0 = 0.1
#: ISO 8608 waviness exponent
WAVINESS = 2.0
#: the spatial frequency band of the classification [cycles/m]
N_BAND = (0.011, 2.83)
#: geometric mean Gd(n0) of each ISO 8608 class [m^3] (= m^2 / (cycles/m)); classes a factor 4 apart
GD_N0 = {c: 16e-6 * 4.0 ** k for k, c in enumerate("ABCDEFGH")}

_TWO_PI = 2.0 * math.pi


def check_class(road_class: str) -> str:
    """The ISO 8608 class letter, upper case; ValueError for an unknown class."""
    c = str(road_class).upper()
    if c not in GD_N0:
        raise ValueError(f"ISO 8608 road class {road_class!r}: must be one of {', '.join(GD_N0)}")
    return c


class Iso8608Harmonics:
    """The harmonics (G1) of a seeded ISO 8608 profile.

    Parameters
    ----------
    Gd_n0 : float
        Gd(n0) [m^3] (:data:`GD_N0` of the class); 0 gives a flat road.
    length : float
        Record length L [m]: the frequency grid is k / L and the profile repeats after L.
    seed : int
        Seed of the phases (a whole number >= 0).
    band : (n_min, n_max)
        Spatial frequencies kept [cycles/m].
    w : float
        Waviness.

    Attributes ``k``, ``n`` [cycles/m], ``amplitude`` [m], ``phase`` [rad] are tuples
    in increasing k; ``terms`` holds (a_k, 2 pi n_k, phi_k) for evaluation.
    """

    def __init__(self, Gd_n0: float, length: float, seed: int = 0, band=N_BAND, w: float = WAVINESS):
        n_min, n_max = (float(b) for b in band)
        if not (math.isfinite(Gd_n0) and Gd_n0 >= 0.0):
            raise ValueError(f"Gd(n0) = {Gd_n0} m^3: must be finite and >= 0")
        if not (math.isfinite(length) and length > 0.0):
            raise ValueError(f"road length = {length} m: must be positive")
        if not 0.0 < n_min < n_max < math.inf:
            raise ValueError(f"band ({n_min}, {n_max}) cycles/m: need 0 < n_min < n_max")
        if not math.isfinite(w):
            raise ValueError(f"waviness = {w}: must be finite")
        if not (float(seed) == int(seed) and int(seed) >= 0):
            raise ValueError(f"seed = {seed}: must be a whole number >= 0")
        self.Gd_n0, self.length, self.seed = float(Gd_n0), float(length), int(seed)
        self.band, self.w = (n_min, n_max), float(w)
        L = self.length
        k_min = max(1, math.ceil(n_min * L - 1e-9))
        k_max = math.floor(n_max * L + 1e-9)
        rng = random.Random(self.seed)
        phases = [_TWO_PI * rng.random() for _ in range(k_max)]  # phi_k for k = 1 .. k_max
        ks = range(k_min, k_max + 1)
        self.k = tuple(ks)
        self.n = tuple(k / L for k in ks)
        self.amplitude = tuple(math.sqrt(2.0 * self.Gd_n0 * (n / N0) ** (-self.w) / L) for n in self.n)
        self.phase = tuple(phases[k - 1] for k in ks)
        self.terms = tuple((a, _TWO_PI * n, p) for a, n, p in zip(self.amplitude, self.n, self.phase))

    def __len__(self) -> int:
        return len(self.k)

    def z(self, x: float) -> float:
        """Profile height (G1) at distance x [m]."""
        cos = math.cos
        return sum([a * cos(om * x + p) for a, om, p in self.terms])

    @property
    def variance(self) -> float:
        """Variance of the profile, sum a_k^2 / 2 [m^2]."""
        return 0.5 * sum(a * a for a in self.amplitude)


class RoadEvent:
    """A raised-cosine bump (G2) of ``height`` [m] over [x0, x0 + length] [m]; negative: a pothole."""

    def __init__(self, x0: float, length: float, height: float):
        if not (math.isfinite(length) and length > 0.0):
            raise ValueError(f"event length = {length} m: must be positive")
        if not (math.isfinite(x0) and math.isfinite(height)):
            raise ValueError(f"event x0 = {x0} m, height = {height} m: must be finite")
        self.x0, self.length, self.height = float(x0), float(length), float(height)

    def z(self, x: float) -> float:
        """Height (G2) at distance x [m]."""
        s = (x - self.x0) / self.length
        if s < 0.0 or s > 1.0:
            return 0.0
        return 0.5 * self.height * (1.0 - math.cos(_TWO_PI * s))


@dataclass(frozen=True)
class RoadParameters(_Group):
    """The parameters of a :class:`RoadSource` (and of the RoadProfile FMU)."""

    speed: float = default("speed")
    Gd_n0: float = default("Gd_n0")
    road_length: float = default("road_length")
    road_seed: float = default("road_seed")
    n_min: float = default("n_min")
    n_max: float = default("n_max")
    waviness: float = default("waviness")
    event_x0: float = default("event_x0")
    event_length: float = default("event_length")
    event_height: float = default("event_height")
    road_delay: float = default("road_delay")

    def _check_relations(self):
        if self.road_seed != int(self.road_seed):
            raise ValueError(f"parameter road_seed = {self.road_seed}: must be a whole number")
        if not self.n_min < self.n_max:
            raise ValueError(f"parameter n_min = {self.n_min} 1/m: must be smaller than n_max = {self.n_max} 1/m")


class RoadSource:
    """The road height under the tyre over time, (G3), at a constant speed.

    Parameters
    ----------
    speed : float
        Vehicle speed V [m/s].
    profile : Iso8608Harmonics, optional
        The random part (None: none).
    event : RoadEvent, optional
        A bump or pothole (None: none).
    delay : float
        Delay d of (G4) [s] (0: none).

    For the FMU it carries a time ``t`` [s] (its state): :meth:`z_now` is z_r(t).
    """

    def __init__(self, speed: float, profile: Iso8608Harmonics | None = None, event: RoadEvent | None = None,
                 delay: float = 0.0):
        if not (math.isfinite(speed) and speed > 0.0):
            raise ValueError(f"speed = {speed} m/s: must be positive")
        if not (math.isfinite(delay) and delay >= 0.0):
            raise ValueError(f"road delay = {delay} s: must be >= 0")
        self.speed = float(speed)
        self.delay = float(delay)
        self.profile = profile if profile is not None and len(profile) and profile.Gd_n0 > 0.0 else None
        self.event = event if event is not None and event.height != 0.0 else None
        self.z0 = self.profile.z(0.0) if self.profile is not None else 0.0
        self.t = 0.0

    @classmethod
    def from_parameters(cls, p: RoadParameters) -> RoadSource:
        """The source of the RoadProfile FMU's parameters (Gd_n0 = 0: no random part; event_height = 0: no event)."""
        rnd = Iso8608Harmonics(p.Gd_n0, p.road_length, int(p.road_seed), (p.n_min, p.n_max), p.waviness) \
            if p.Gd_n0 > 0.0 else None
        ev = RoadEvent(p.event_x0, p.event_length, p.event_height) if p.event_height != 0.0 else None
        return cls(p.speed, rnd, ev, p.road_delay)

    def z_r(self, t: float) -> float:
        """Road height under the tyre at time t [s], (G3)-(G4) [m]."""
        t = t - self.delay
        if t < 0.0:
            return 0.0
        x = self.speed * t
        z = 0.0
        if self.profile is not None:
            z = self.profile.z(x) - self.z0
        if self.event is not None:
            z += self.event.z(x)
        return z

    def z_now(self) -> float:
        return self.z_r(self.t)

    def get_state(self) -> list[float]:
        return [self.t]

    def set_state(self, s) -> None:
        (self.t,) = (float(v) for v in s)
