"""``python -m vga_fmu.vehicle.ride_design``: the model-based ride design of the default car
(:mod:`vga_fmu.vehicle.ride_design`)."""

from __future__ import annotations

import argparse
import json

from ..vehicle.ride_design import design


def main(argv=None) -> int:
    """The weights and predictions of the model-based ride design, as JSON on stdout."""
    ap = argparse.ArgumentParser(description="The model-based ride design (weights and predictions) for the "
                                             "default car")
    ap.add_argument("--f-act", type=float, default=200.0, help="actuator force bandwidth [Hz]")
    ap.add_argument("--rho", type=float, default=0.01, help="force weight")
    ap.add_argument("--speed-kmh", type=float, default=80.0)
    a = ap.parse_args(argv)
    d = design(f_act=a.f_act, rho=a.rho, speed_kmh=a.speed_kmh)
    print(json.dumps({"w_s": d.w_s, "w_t": d.w_t, "r_s_rear": d.r_s_rear, "projection_residual": d.projection_residual,
                      "predicted": {str(k): v for k, v in d.predicted.items()}}, indent=1))
    return 0
