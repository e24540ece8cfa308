"""FMU script: RoadProfile (road height under the tyre over time: ISO 8608 random road, bump, pothole).

The generator is :mod:`vga_fmu.vehicle.roadgen` (the same one the master's road
signals use): z_r(t) = z(V t) - z(0) + z_event(V t), (G1)-(G3). No inputs; the
state is the time, taken from the host's communication points.
"""

from ..slave import VgaSlave
from ...vehicle.roadgen import RoadParameters, RoadSource

_P = ("speed", "Gd_n0", "road_length", "road_seed", "n_min", "n_max", "waviness",
      "event_x0", "event_length", "event_height", "road_delay")


class RoadProfile(VgaSlave):
    """Road height under the tyre at a constant speed: an ISO 8608 random profile (seeded harmonics) plus a raised-cosine bump or pothole."""

    ORDER = 90
    OUTPUTS = (("z_r", ()),)
    PARAMETERS = _P
    DEFAULT_STEP = 1e-3

    _t_start = 0.0
    _t_step = 0.0

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t_start = float(start_time)

    def make_model(self):
        road = RoadSource.from_parameters(RoadParameters(**self.params(*_P)))
        road.t = self._t_start
        return road

    def compute_outputs(self):
        self.z_r = self.model.z_now()

    def do_step(self, current_time, step_size):
        self._t_step = current_time  # the step ends at current_time + step_size (see advance)
        return super().do_step(current_time, step_size)

    def advance(self, h):
        self.model.t = self._t_step + h
