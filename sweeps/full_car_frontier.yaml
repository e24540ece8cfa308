# The comfort-power frontier of the model-based ride controller (docs/full-vehicle.md, "The
# frontier"): the force weight rho_ride of the LQR (the design's main weight; the travel and
# tyre-load weights re-designed for each point's speed and rho by ride_point) for the EM car
# (f_act_ride 200 Hz) and the VGA car (f_act_ride 20 Hz, its force loop's first-order fit at the
# 200 N amplitude of the forces this law asks: docs/ride-control.md, "The VGA's force loop"), on
# class B and C at 80 km/h and class C at 50 km/h.
# The passive car of each point is the reference; the skyhook VGA car is the map's. One command:
#   vga-fmu sweep sweeps/full_car_frontier.yaml --workers 2
name: full_car_frontier
scenario: ../scenarios/full_car_iso8608_C.yaml
point: vga_fmu.sweep:ride_point
fixed: {ctl.ride_model: true, ctl.f_act_ride: 20.0}
points:
  - {road.class: C, road.speed_kmh: 80, em_ctl.rho_ride: 0.01, ctl.rho_ride: 1.0}
  - {road.class: C, road.speed_kmh: 80, em_ctl.rho_ride: 0.1, ctl.rho_ride: 10.0}
  - {road.class: C, road.speed_kmh: 80, em_ctl.rho_ride: 1.0, ctl.rho_ride: 100.0}
  - {road.class: B, road.speed_kmh: 80, em_ctl.rho_ride: 0.01, ctl.rho_ride: 1.0}
  - {road.class: B, road.speed_kmh: 80, em_ctl.rho_ride: 0.1, ctl.rho_ride: 10.0}
  - {road.class: B, road.speed_kmh: 80, em_ctl.rho_ride: 1.0, ctl.rho_ride: 100.0}
  - {road.class: C, road.speed_kmh: 50, em_ctl.rho_ride: 0.01, ctl.rho_ride: 1.0}
  - {road.class: C, road.speed_kmh: 50, em_ctl.rho_ride: 0.1, ctl.rho_ride: 10.0}
  - {road.class: C, road.speed_kmh: 50, em_ctl.rho_ride: 1.0, ctl.rho_ride: 100.0}
metrics: [seat_wk_rms_passive, seat_wk_rms_active, seat_wk_rms_em,
          travel_rms_FL_passive, travel_rms_FL_active, travel_rms_FL_em,
          tyre_load_rms_FL_passive, tyre_load_rms_FL_active, tyre_load_rms_FL_em,
          travel_rms_RR_passive, travel_rms_RR_active, travel_rms_RR_em,
          tyre_load_rms_RR_passive, tyre_load_rms_RR_active, tyre_load_rms_RR_em,
          vga_bus_power_mean, em_bus_power_mean]
labels:
  road.class: {label: class}
  road.speed_kmh: {label: speed, unit: km/h}
  em_ctl.rho_ride: {label: EM force weight rho}
  ctl.rho_ride: {label: VGA force weight rho}
