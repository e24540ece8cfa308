# Comfort and energy map of the three cars of scenarios/full_car_iso8608_C.yaml (the passive
# car, the car with four VGAs, the car with four direct-drive electromagnetic actuators) over
# ISO 8608 road classes A, B, C at 50, 80 and 120 km/h (docs/full-vehicle.md, "Comfort and energy
# map"). Each point is one co-simulation of the 13 FMUs for 12 s (metrics from 2 s on), on the
# scenario's seeded left/right tracks with the road class and speed of the point; the rear
# wheels' delay follows the speed (same wheelbase). The EM car's model-based controller takes the
# travel and tyre-load weights designed for the point's speed (point function ride_point: a
# speed-scheduled design, vga_fmu.vehicle.ride_design.design_weights), the VGA car's skyhook the
# gain designed for it (vga_fmu.vehicle.ride_design.skyhook_gain). One command:
#   vga-fmu sweep sweeps/full_car_map.yaml --workers 2
name: full_car_map
scenario: ../scenarios/full_car_iso8608_C.yaml
point: vga_fmu.sweep:ride_point
grid:
  road.class: [A, B, C]
  road.speed_kmh: [50, 80, 120]
# The power metrics are named once, here (anchors &...); the labels and the plot use the aliases
# (*...): the mean power at the 48 V bus (the drives' losses included, regeneration returned).
metrics: [seat_wk_rms_passive, seat_wk_rms_active, seat_wk_rms_em,
          roll_rate_rms_passive, roll_rate_rms_active, roll_rate_rms_em,
          travel_rms_FL_passive, travel_rms_FL_active, travel_rms_FL_em,
          tyre_load_rms_FL_passive, tyre_load_rms_FL_active, tyre_load_rms_FL_em,
          travel_rms_RR_passive, travel_rms_RR_active, travel_rms_RR_em,
          tyre_load_rms_RR_passive, tyre_load_rms_RR_active, tyre_load_rms_RR_em,
          &vga_power vga_bus_power_mean, &em_power em_bus_power_mean,
          &vga_FL vga_bus_power_FL, &vga_FR vga_bus_power_FR, &vga_RL vga_bus_power_RL, &vga_RR vga_bus_power_RR,
          &em_FL em_bus_power_FL, &em_FR em_bus_power_FR, &em_RL em_bus_power_RL, &em_RR em_bus_power_RR]
labels:
  road.class: {label: class}
  road.speed_kmh: {label: speed, unit: km/h}
  seat_wk_rms_passive: {label: passive, unit: m/s2}
  seat_wk_rms_active: {label: VGA, unit: m/s2}
  seat_wk_rms_em: {label: EM, unit: m/s2}
  roll_rate_rms_passive: {label: passive, unit: rad/s}
  roll_rate_rms_active: {label: VGA, unit: rad/s}
  roll_rate_rms_em: {label: EM, unit: rad/s}
  *vga_power : {label: VGA car (4 actuators), unit: W}
  *em_power : {label: EM car (4 actuators), unit: W}
plot:
  x: road.speed_kmh
  group: [road.class]
  y:
    - {y: [seat_wk_rms_passive, seat_wk_rms_active, seat_wk_rms_em], label: seat Wk RMS (ISO 2631-1)}
    - {y: [*vga_power, *em_power], label: mean bus power per car}
    - {y: [roll_rate_rms_passive, roll_rate_rms_active, roll_rate_rms_em], label: roll rate RMS}
  title: "Full car on ISO 8608 roads: comfort and power of the passive, VGA and EM cars"
