"""Inputs between communication points, for the FMUs that a vehicle model couples.

An FMI 2.0 co-simulation slave sees its inputs only at the communication points
t_k (pythonfmu 0.7 cannot take input derivatives, fmi2SetRealInputDerivatives).
Holding an input over [t_k, t_k + H_k) (zero-order hold) delays it by H_k / 2
on average; for the actuator at H = 1 ms that alone costs 8.5 N RMS in F_act on
the Fig. 11 case (docs/vehicle-integration.md). :class:`InputExtrapolation`
instead continues each input linearly from the last two communication points,

    u(t_k + s) = u_k + (u_k - u_{k-1}) / H_{k-1} * s,   0 <= s < H_k,     (E1)

which is exact for inputs linear in time and has an error of
O(H^2 d2u/dt2) otherwise (the host's step may vary: H_{k-1} is the length of
the previous step).

Start-up. At the first step (t_0) there is no previous point: the step is
integrated with the input held, and the model state at t_0 is kept. At the
second step, once u_1 is known, the first step is integrated again from that
state with u interpolated linearly between u_0 and u_1 (E2), then the second
step proceeds with (E1). So the host reads the outputs at t_1 from the held
first step, and the state carries the corrected one from t_1 on: the only
place where an output once reported is revised. Without it a lag of the first
step persists through the slow modes of the actuator's force loop (3.0 N RMS
instead of 0.2 N on the Fig. 11 case at H = 1 ms).

Standard library only (bundled in FMUs).
"""

from __future__ import annotations

import math


def extrapolate(u_k: float, u_prev: float, h_prev: float, s: float) -> float:
    """Linear continuation (E1) of an input from the last two communication points.

    u_k at t_k, u_prev at t_k - h_prev; returns u(t_k + s).
    """
    return u_k + (u_k - u_prev) / h_prev * s


class InputExtrapolation:
    """Piecewise-linear inputs over communication steps, with the start-up correction (E2).

    Parameters
    ----------
    n : int
        Number of inputs.

    ``step(u, H, integrate, model)`` advances ``model`` (anything with
    ``get_state()`` / ``set_state()``) over a communication step of length H
    with inputs ``u`` at its start, by calling ``integrate(u0, du, H)``, which
    must advance the model over H with the inputs u0 + du * s (s from 0 to H).
    """

    def __init__(self, n: int):
        self.n = n
        self.u_last: list[float] | None = None  # inputs at the last communication point
        self.h_last = 0.0  # length of the step that started there
        self.du_last = [0.0] * n  # the slopes that step was integrated with
        self.pending: list[float] | None = None  # model state there, while that step was held

    def slopes(self, u) -> list[float]:
        """du/dt over the coming step from (E1); zeros when there is no previous point."""
        if self.u_last is None:
            return [0.0] * self.n
        return [(a - b) / self.h_last for a, b in zip(u, self.u_last)]

    def step(self, u, H: float, integrate, model) -> None:
        u = [float(v) for v in u]
        if self.pending is not None:  # (E2): redo the held first step with the now known slope
            model.set_state(self.pending)
            integrate(self.u_last, self.slopes(u), self.h_last)
            self.pending = None
        du = self.slopes(u)
        if self.u_last is None:
            self.pending = model.get_state()
        integrate(u, du, H)
        self.u_last, self.h_last, self.du_last = u, float(H), du

    def at_end(self) -> tuple:
        """The inputs as continued to the end of the last step, u_k + du H_k by (E1).

        What the model state at that point was integrated with, and so what
        outputs with direct feedthrough are evaluated with there until the host
        sets new inputs (docs/model.md, "FMU semantics").
        """
        h = self.h_last  # a list, not a generator: compiled, a generator costs more than the sums
        return tuple([u + d * h for u, d in zip(self.u_last, self.du_last)])

    # --- state (plain floats, for FMU get/set state) ------------------------------
    def get_state(self) -> list[float]:
        """[has_last, h_last, u_last (n), du_last (n), has_pending, pending...]."""
        s = [0.0 if self.u_last is None else 1.0, self.h_last]
        s += self.u_last if self.u_last is not None else [0.0] * self.n
        s += self.du_last
        s += [0.0] if self.pending is None else [1.0] + list(self.pending)
        return s

    def set_state(self, s) -> None:
        s = [float(v) for v in s]
        n = self.n
        self.h_last = s[1]
        self.u_last = s[2:2 + n] if s[0] else None
        self.du_last = s[2 + n:2 + 2 * n]
        self.pending = s[3 + 2 * n:] if s[2 + 2 * n] else None


def substeps(H: float, dt: float) -> tuple[int, float]:
    """(n, H / n): the fewest equal substeps of H that are at most dt long."""
    n = max(1, math.ceil(H / dt - 1e-9))
    return n, H / n


class Coupled:
    """A library model behind a communication step, with its inputs from (E1)/(E2).

    ``model`` has ``get_state()``, ``set_state()`` and
    ``advance(*u0, H, *du)``: advance over H with input j equal to
    u0[j] + du[j] * s. ``step(u, H)`` advances it over one communication step
    with inputs ``u`` at its start. The state is the model's state followed by
    that of the extrapolation.
    """

    def __init__(self, model, n_inputs: int):
        self.model = model
        self.inputs = InputExtrapolation(n_inputs)

    def _integrate(self, u0, du, H):
        self.model.advance(*u0, H, *du)

    def step(self, u, H: float) -> None:
        self.inputs.step(u, H, self._integrate, self.model)

    def get_state(self) -> list[float]:
        s = self.model.get_state()
        return [float(len(s))] + s + self.inputs.get_state()

    def set_state(self, s) -> None:
        m = int(s[0])
        self.model.set_state(s[1:1 + m])
        self.inputs.set_state(s[1 + m:])
