"""Ride comfort: the ISO 2631-1 frequency weighting Wk of vertical whole-body vibration.

ISO 2631-1:1997 ("Mechanical vibration and shock - Evaluation of human exposure
to whole-body vibration", Annex A; the same parameters in ISO 8041) defines each
weighting as a product of analogue transfer functions in p = j 2 pi f, with
omega_i = 2 pi f_i:

    band limiting, high pass:  H_h = p^2 / (p^2 + omega1 p / Q1 + omega1^2)              (W1)
    band limiting, low pass:   H_l = omega2^2 / (p^2 + omega2 p / Q2 + omega2^2)          (W2)
    acceleration-velocity:     H_t = (1 + p / omega3) / (1 + p / (Q4 omega4) + p^2 / omega4^2)   (W3)
    upward step:               H_s = (p^2 + omega5 p / Q5 + omega5^2) / (p^2 + omega6 p / Q6 + omega6^2)  (W4)

    W = K H_h H_l H_t H_s                                                               (W5)

For Wk (vertical, z axis, seated/standing/recumbent): f1 = 0.4 Hz, Q1 = 1/sqrt 2,
f2 = 100 Hz, Q2 = 1/sqrt 2, f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz, Q5 = 0.91,
f6 = 3.35 Hz, Q6 = 0.91, K = 1 (:data:`WEIGHTINGS`). |W| reproduces the
standard's Table 3 (e.g. 0.482 at 1 Hz, 1.054 at 6.3 Hz, 0.405 at 31.5 Hz;
``tests/test_comfort.py``).

In the time domain (:func:`weight`) each factor is one second-order digital
section by the bilinear transform, prewarped at the section's own corner
(omega1, omega2, omega4 and sqrt(omega5 omega6)) so that each corner is exact;
the sample interval must resolve the band limit (dt <= 1 / (4 f2) = 2.5 ms). The
weighted RMS (:func:`weighted_rms`) filters the whole record from its first
sample (zero initial state) and takes the RMS over a window, so the window
should start after the filter's settling (the 0.4 Hz high pass: about 2 s).

numpy (results analysis, after a run), imported by the functions that need it: the weighting's
sections (:data:`WEIGHTINGS`, :func:`analog_sections`) are standard library only, so that the
FullCarController FMU's ride design can bundle them.
"""

from __future__ import annotations

import math

_Q = 1.0 / math.sqrt(2.0)

#: parameters of the weightings (ISO 2631-1 Table A.1 / ISO 8041); None: the factor is absent (1)
WEIGHTINGS = {
    "Wk": {"f1": 0.4, "Q1": _Q, "f2": 100.0, "Q2": _Q, "f3": 12.5, "f4": 12.5, "Q4": 0.63,
           "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91, "K": 1.0},
}


def _params(name: str) -> dict:
    try:
        return WEIGHTINGS[name]
    except KeyError:
        raise ValueError(f"unknown weighting {name!r} (known: {', '.join(WEIGHTINGS)})") from None


def analog_sections(name: str = "Wk") -> list[tuple[tuple, tuple, float]]:
    """The factors (W1)-(W4) as ((b2, b1, b0), (a2, a1, a0), prewarp omega [rad/s]):
    H(p) = (b2 p^2 + b1 p + b0) / (a2 p^2 + a1 p + a0); the gain K goes into the first."""
    P = _params(name)
    w = {k: 2.0 * math.pi * P[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
    w1, w2, w3, w4, w5, w6 = (w[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    K = P["K"]
    return [
        ((K, 0.0, 0.0), (1.0, w1 / P["Q1"], w1 * w1), w1),  # (W1)
        ((0.0, 0.0, w2 * w2), (1.0, w2 / P["Q2"], w2 * w2), w2),  # (W2)
        ((0.0, 1.0 / w3, 1.0), (1.0 / (w4 * w4), 1.0 / (P["Q4"] * w4), 1.0), w4),  # (W3)
        ((1.0, w5 / P["Q5"], w5 * w5), (1.0, w6 / P["Q6"], w6 * w6), math.sqrt(w5 * w6)),  # (W4)
    ]


def response(f, name: str = "Wk") -> np.ndarray:
    """The analogue weighting W(j 2 pi f), (W5), at frequencies f [Hz] (complex)."""
    import numpy as np

    p = 1j * 2.0 * math.pi * np.asarray(f, dtype=float)
    H = np.ones(p.shape, dtype=complex)
    for (b2, b1, b0), (a2, a1, a0), _ in analog_sections(name):
        H = H * (b2 * p * p + b1 * p + b0) / (a2 * p * p + a1 * p + a0)
    return H


def digital_sections(dt: float, name: str = "Wk") -> list[tuple[tuple, tuple]]:
    """The sections of (W5) as digital biquads ((B0, B1, B2), (1, A1, A2)) for the sample interval dt [s].

    Bilinear transform p = c (1 - 1/z) / (1 + 1/z) with c = omega / tan(omega dt / 2) at each
    section's prewarp frequency omega.
    """
    f2 = _params(name)["f2"]
    if not (dt > 0 and dt <= 0.25 / f2 + 1e-15):
        raise ValueError(f"sample interval {dt:g} s does not resolve the band limit f2 = {f2:g} Hz of "
                         f"{name} (need dt <= {0.25 / f2:g} s)")
    out = []
    for (b2, b1, b0), (a2, a1, a0), wp in analog_sections(name):
        c = wp / math.tan(0.5 * wp * dt)
        cc = c * c
        B = (b2 * cc + b1 * c + b0, 2.0 * (b0 - b2 * cc), b2 * cc - b1 * c + b0)
        A = (a2 * cc + a1 * c + a0, 2.0 * (a0 - a2 * cc), a2 * cc - a1 * c + a0)
        out.append((tuple(b / A[0] for b in B), (1.0, A[1] / A[0], A[2] / A[0])))
    return out


def digital_response(f, dt: float, name: str = "Wk") -> np.ndarray:
    """Frequency response of :func:`weight` at f [Hz] (complex)."""
    import numpy as np

    z1 = np.exp(-1j * 2.0 * math.pi * np.asarray(f, dtype=float) * dt)  # 1/z
    H = np.ones(z1.shape, dtype=complex)
    for (B0, B1, B2), (_, A1, A2) in digital_sections(dt, name):
        H = H * (B0 + B1 * z1 + B2 * z1 * z1) / (1.0 + A1 * z1 + A2 * z1 * z1)
    return H


def weight(x, dt: float, name: str = "Wk") -> np.ndarray:
    """The signal x sampled every dt [s], weighted by (W5) from a zero initial state."""
    import numpy as np

    y = [float(v) for v in np.asarray(x, dtype=float)]
    for (B0, B1, B2), (_, A1, A2) in digital_sections(dt, name):
        s1 = s2 = 0.0  # transposed direct form II
        for i, u in enumerate(y):
            v = B0 * u + s1
            s1 = B1 * u - A1 * v + s2
            s2 = B2 * u - A2 * v
            y[i] = v
    return np.array(y)


def weighted_rms(x, dt: float, start: int = 0, stop: int | None = None, name: str = "Wk") -> float:
    """RMS of the weighted signal over samples start:stop (the filter runs from sample 0)."""
    import numpy as np

    y = weight(x, dt, name)[start:stop]
    return float(np.sqrt(np.mean(y * y))) if y.size else float("nan")


#: ISO 2631-1:1997 Annex C.2.3 (public transport comfort): the likely reactions to an overall
#: weighted acceleration a_w [m/s2], as (lower, upper, reaction); the standard's bands overlap
COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


def comfort_label(a_w: float) -> str:
    """The ISO 2631-1 Annex C comfort reaction to the weighted RMS acceleration ``a_w`` [m/s2].

    The bands of :data:`COMFORT_BANDS` (lower bound inclusive, upper exclusive) overlap: a value in
    two bands gets both, ``"a little uncomfortable to fairly uncomfortable"`` (0.5 to 0.63 m/s2).
    The standard's bands are for the overall vibration total value of all axes; applied to the
    vertical seat Wk RMS alone they read the vertical part of it.
    """
    a = float(a_w)
    if not math.isfinite(a) or a < 0.0:
        raise ValueError(f"a weighted RMS acceleration is a finite number >= 0, got {a_w!r}")
    hits = [name for lo, hi, name in COMFORT_BANDS if lo <= a < hi]
    return " to ".join(hits)
