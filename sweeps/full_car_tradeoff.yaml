# Comfort against power as the skyhook gain c_sky varies (set on both controllers; only the VGA
# car's `ctl` uses it: the EM car's `em_ctl` runs its model-based law, whose metrics stay in the
# sweep.csv as the reference), on ISO 8608 class B and C roads at 80 km/h (docs/full-vehicle.md,
# "Comfort and energy map"). 0 leaves the attitude control and the levelling on and removes the
# skyhook damping of the heave.
#   vga-fmu sweep sweeps/full_car_tradeoff.yaml --workers 2
name: full_car_tradeoff
scenario: ../scenarios/full_car_iso8608_C.yaml
point: vga_fmu.sweep:road_point
fixed:
  road.speed_kmh: 80
grid:
  road.class: [B, C]
  "*.c_sky": [0.0, 1000.0, 2500.0, 5000.0, 8000.0]
# the power metrics, named once (see sweeps/full_car_map.yaml)
metrics: [seat_wk_rms_passive, seat_wk_rms_active, seat_wk_rms_em,
          &vga_power vga_bus_power_mean, &em_power em_bus_power_mean,
          roll_rate_rms_active, roll_rate_rms_em, travel_rms_FL_active, travel_rms_FL_em]
labels:
  road.class: {label: class}
  "*.c_sky": {label: c_sky, unit: N.s/m}
  seat_wk_rms_passive: {label: passive, unit: m/s2}
  seat_wk_rms_active: {label: VGA car, unit: m/s2}
  seat_wk_rms_em: {label: EM car, unit: m/s2}
  *vga_power : {label: VGA car, unit: W}
  *em_power : {label: EM car, unit: W}
plot:
  x: "*.c_sky"
  group: [road.class]
  y:
    - {y: [seat_wk_rms_active], x: [*vga_power], label: "seat Wk RMS, VGA car [m/s2]",
       xlabel: "mean bus power, VGA car [W] (symmetric log scale)", logx: true}
    - {y: [seat_wk_rms_passive, seat_wk_rms_active], label: seat Wk RMS}
  title: "VGA car: comfort against power as c_sky varies (labels: c_sky in N.s/m), 80 km/h"
