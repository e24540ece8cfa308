# Passive versus VGA-skyhook over a bump: a road speed hump, 7.5 cm high
# and 3.7 m long (raised cosine), at 30 km/h: 0.44 s over it, reached at 0.6 s.
# As quarter_car_iso8608_C.yaml: `passive` holds F_act at m_l g, `car` carries the
# VGA under skyhook control (wiring quarter_car), both on the same road. The linear
# tyre never lifts off here (tyre_load_min > -1). docs/vehicle-integration.md, section 7.
name: quarter_car_bump
description: >-
  Speed hump (7.5 cm x 3.7 m raised cosine) at 30 km/h: passive quarter car (F_act = m_l g) beside
  the same car with the VGA under skyhook control
wiring: quarter_car
components:
  passive: {fmu: QuarterCar}
inputs:
  car.z_r: &road
    bump: {height: 0.075, length: 3.7, x0: 5.0, speed_kmh: 30}
  passive.z_r: *road
  passive.F_act: 3433.5            # m_l g = 350 kg * 9.81 m/s2: the static load, held
simulation: {stop_time: 3.0, step: 1.0e-3}   # VgaActuator's validated step
record:
  interval: 1.0e-3
  variables: [car.z_r, passive.a_s, car.a_s, passive.travel, car.travel, passive.F_tyre_dyn,
              car.F_tyre_dyn, skyhook.F_ref, actuator.F_act, actuator.P_elec, actuator.E_elec, actuator.E_bus, actuator.P_bus,
              actuator.gamma]
summary:
  body_acc_rms_passive: {rms: passive.a_s}
  body_acc_rms_active: {rms: car.a_s}
  body_acc_wk_rms_passive: {rms_wk: passive.a_s}
  body_acc_wk_rms_active: {rms_wk: car.a_s}
  body_acc_peak_passive: {max_abs: passive.a_s}
  body_acc_peak_active: {max_abs: car.a_s}
  travel_rms_passive: {rms: passive.travel}
  travel_rms_active: {rms: car.travel}
  travel_peak_passive: {max_abs: passive.travel}
  travel_peak_active: {max_abs: car.travel}
  tyre_load_rms_passive: {rms: passive.F_tyre_dyn, divide_by: "(passive.m_s + passive.m_u) * passive.g", unit: "1"}
  tyre_load_rms_active: {rms: car.F_tyre_dyn, divide_by: "(car.m_s + car.m_u) * car.g", unit: "1"}
  tyre_load_min_passive: {min: passive.F_tyre_dyn, divide_by: "(passive.m_s + passive.m_u) * passive.g", unit: "1"}
  tyre_load_min_active: {min: car.F_tyre_dyn, divide_by: "(car.m_s + car.m_u) * car.g", unit: "1"}
  force_tracking_rms: {rms: [actuator.F_act, skyhook.F_ref]}
  power_mean: {mean_rate: actuator.E_elec}
  power_peak: {max: actuator.P_elec}
  energy: {delta: actuator.E_elec}
  # bus power (the headline: drive losses included, vga_fmu.converter) beside the terminal power_mean
  vga_bus_power_mean: {mean_rate: actuator.E_bus}
plots:
  - file: quarter_car_bump.png
    title: "Speed hump 7.5 cm x 3.7 m at 30 km/h: passive vs VGA skyhook"
    columns: 2
    panels:
      - {y: [passive.a_s, car.a_s], labels: [passive, VGA skyhook], ylabel: "body acceleration [m/s2]"}
      - {y: [passive.travel, car.travel], labels: [passive, VGA skyhook], ylabel: "suspension travel [m]"}
      - {y: [passive.F_tyre_dyn, car.F_tyre_dyn], labels: [passive, VGA skyhook], ylabel: "dynamic tyre load [N]"}
      - {y: [actuator.P_elec], labels: [VGA skyhook], ylabel: "actuator electrical power [W]"}
# What this run must show (vga-fmu run / vga-fmu test exit 1 otherwise): the VGA under skyhook
# control improves on the passive car. Measured with the fmu backend as shipped; each reason gives
# the value, the margin and why.
expect:
  body_acc_rms_active:
    max: 1.0
    reason: 0.890 m/s2 measured, 12 % margin, and 30 % below the passive car's 1.420 m/s2
  body_acc_wk_rms_active:
    max: 0.60
    reason: 0.527 m/s2 measured, 14 % margin, and 21 % below the passive car's 0.760 m/s2
  travel_peak_active:
    max: 0.055
    reason: 47.3 mm measured, 16 % margin, and 19 % below the passive car's 68.2 mm
  tyre_load_min_active:
    min: -0.42
    reason: >-
      -0.359 of the static load measured (the wheel keeps contact, -1 would lift it), 17 %
      margin, and above the passive car's -0.460
  force_tracking_rms:
    max: 42.0
    reason: 34.9 N measured (the VGA's hold on), 20 % margin
  energy:
    value: 60.7
    rel_tol: 0.10
    reason: 60.7 J measured (E_elec of the actuator over 3 s; the VGA's hold on, 64.5 J without), +-10 %
