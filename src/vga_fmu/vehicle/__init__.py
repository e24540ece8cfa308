"""The vehicle side of vga-fmu: the actuator in a car.

Submodules:

* :mod:`.quarter_car`: the quarter car with the VGA on its wishbone, (V1)-(V4);
* :mod:`.skyhook`: the quarter car's skyhook law with ride-height levelling, (S1)-(S3);
* :mod:`.roadgen`, :mod:`.road`: the road generator (ISO 8608, bumps, potholes) and its numpy tools;
* :mod:`.comfort`: ISO 2631-1 frequency weighting.

The actuator physics (kinematics, drive, control, actuator, coupling) stays in
the top-level package. The quarter car's names are re-exported here, so
``from vga_fmu.vehicle import QuarterCar`` works as before the move; the other
modules are imported by their names here (``vga_fmu.vehicle.skyhook``, ...). Only the
quarter car is imported here: an FMU that imports ``vga_fmu.vehicle`` bundles
only what it needs (and nothing with numpy).
"""

from .quarter_car import QuarterCar, QuarterCarParameters, alpha_of_travel, state_matrices, trapezoidal_matrices

__all__ = ["QuarterCar", "QuarterCarParameters", "alpha_of_travel", "state_matrices", "trapezoidal_matrices"]
