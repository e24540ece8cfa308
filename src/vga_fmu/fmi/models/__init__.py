"""The registry of the FMUs: the five components of the actuator, the whole actuator, and six for
vehicle integration, one small module each.

Each module has a unique name (pythonfmu loads every FMU's script into one shared ``sys.modules``)
and holds one thin class over the library. The builds, the contracts, docs/fmus.md and the tests
that go over every FMU take the names from :data:`FMU_MODULES`.
"""

import importlib

#: contract name -> module of the FMU script
FMU_MODULES = {
    "VgaKinematics": "vga_kinematics_fmu",
    "VgaDrive": "vga_drive_fmu",
    "VgaCurrentController": "vga_current_controller_fmu",
    "VgaAngleController": "vga_angle_controller_fmu",
    "VgaForceController": "vga_force_controller_fmu",
    # vehicle integration: the whole actuator as one FMU
    "VgaActuator": "vga_actuator_fmu",
    "QuarterCar": "quarter_car_fmu",
    "Skyhook": "skyhook_fmu",
    # road input for masters without the road signals (SSP export): vga_fmu.vehicle.roadgen
    "RoadProfile": "road_profile_fmu",
    # full vehicle: vga_fmu.vehicle.full_car, .suspension, .em_actuator
    "FullCar": "full_car_fmu",
    "FullCarController": "full_car_controller_fmu",
    "EmActuator": "em_actuator_fmu",
}


def slave_class(name: str):
    """The slave class of contract FMU ``name``."""
    module = importlib.import_module(f"vga_fmu.fmi.models.{FMU_MODULES[name]}")
    return getattr(module, name)
