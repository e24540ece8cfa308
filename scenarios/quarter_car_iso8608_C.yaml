# Passive versus VGA-skyhook on an ISO 8608 class C road at 80 km/h.
# Two quarter cars on the same road in one run: `passive` holds F_act at the static
# load m_l g (the actuator locked at gamma = 0: the passive spring and damper only);
# `car` is the same car with the VGA (VgaActuator) under skyhook control (wiring
# quarter_car). The metrics skip the first 2 s (the start from rest on a sloping
# road and the settling of the Wk filter). Step 1 ms, the step VgaActuator is validated
# for: its outputs at the communication points are its internal trajectory and its P_elec
# is the mean over each step (so `mean` of P_elec equals the E_elec rate); against 0.5 ms
# every ride metric moves by at most 0.12 %, the mean power by 1.2 %.
# docs/vehicle-integration.md, section 7.
name: quarter_car_iso8608_C
description: >-
  ISO 8608 class C road at 80 km/h, seed 1: passive quarter car (F_act = m_l g) beside
  the same car with the VGA under skyhook control
wiring: quarter_car
components:
  passive: {fmu: QuarterCar}
inputs:
  car.z_r: &road
    iso8608: {class: C, speed_kmh: 80, duration: 12.0, seed: 1}
  passive.z_r: *road
  passive.F_act: 3433.5            # m_l g = 350 kg * 9.81 m/s2: the static load, held
simulation: {stop_time: 12.0, step: 1.0e-3}
record:
  interval: 1.0e-3
  variables: [car.z_r, passive.a_s, car.a_s, passive.travel, car.travel, passive.F_tyre_dyn,
              car.F_tyre_dyn, skyhook.F_ref, actuator.F_act, actuator.P_elec, actuator.E_elec, actuator.E_bus, actuator.P_bus,
              actuator.gamma]
summary:
  body_acc_rms_passive: {rms: passive.a_s, from: 2.0}
  body_acc_rms_active: {rms: car.a_s, from: 2.0}
  body_acc_wk_rms_passive: {rms_wk: passive.a_s, from: 2.0}
  body_acc_wk_rms_active: {rms_wk: car.a_s, from: 2.0}
  travel_rms_passive: {rms: passive.travel, from: 2.0}
  travel_rms_active: {rms: car.travel, from: 2.0}
  travel_peak_passive: {max_abs: passive.travel, from: 2.0}
  travel_peak_active: {max_abs: car.travel, from: 2.0}
  tyre_load_rms_passive: {rms: passive.F_tyre_dyn, from: 2.0, divide_by: "(passive.m_s + passive.m_u) * passive.g", unit: "1"}
  tyre_load_rms_active: {rms: car.F_tyre_dyn, from: 2.0, divide_by: "(car.m_s + car.m_u) * car.g", unit: "1"}
  force_tracking_rms: {rms: [actuator.F_act, skyhook.F_ref], from: 2.0}
  power_mean: {mean_rate: actuator.E_elec, from: 2.0}
  power_peak: {max: actuator.P_elec, from: 2.0}
  energy: {delta: actuator.E_elec, from: 2.0}
  # bus power (the headline: drive losses included, vga_fmu.converter) beside the terminal power_mean
  vga_bus_power_mean: {mean_rate: actuator.E_bus, from: 2.0}
plots:
  - file: quarter_car_iso8608_C.png
    title: "ISO 8608 class C, 80 km/h: passive vs VGA skyhook (RMS and PSD over 2-12 s, as the summary)"
    columns: 3
    panels:
      - {y: [passive.a_s, car.a_s], labels: [passive, VGA skyhook], ylabel: "body acceleration [m/s2]", window: [6.0, 8.0]}
      - {y: [passive.a_s, car.a_s], labels: [passive, VGA skyhook], ylabel: "body acceleration [m/s2]", show: psd, from: 2.0, fmax: 30.0}
      - {y: [passive.a_s, car.a_s], labels: [passive, VGA skyhook], ylabel: "body acceleration [m/s2]", show: running_wk_rms, from: 2.0}
      - {y: [passive.travel, car.travel], labels: [passive, VGA skyhook], ylabel: "suspension travel [m]", show: running_rms, from: 2.0}
      - {y: [passive.F_tyre_dyn, car.F_tyre_dyn], labels: [passive, VGA skyhook], ylabel: "dynamic tyre load [N]", show: running_rms, from: 2.0}
      - {y: [actuator.P_elec], labels: [VGA skyhook], ylabel: "actuator electrical power [W]", window: [6.0, 8.0]}
# What this run must show (vga-fmu run / vga-fmu test exit 1 otherwise): the VGA under skyhook
# control improves on the passive car on the same seeded road. Measured with the fmu backend as
# shipped; each reason gives the value, the margin and why.
expect:
  body_acc_rms_active:
    max: 1.30
    reason: 1.221 m/s2 measured, 6.5 % margin, and below the passive car's 1.362 m/s2
  body_acc_wk_rms_active:
    max: 1.141
    reason: >-
      1.114 m/s2 measured: at most the passive car's 1.141 m/s2 (2.4 % margin; the Wk-weighted
      gain of skyhook on this road is small, so the bound is "not worse than passive")
  travel_rms_active:
    max: 0.0115
    reason: 9.99 mm measured, 15 % margin, and below the passive car's 12.4 mm
  force_tracking_rms:
    max: 30.0
    reason: 25.6 N measured, 17 % margin
  power_mean:
    value: 70.1
    rel_tol: 0.05
    reason: 70.11 W measured (from E_elec over 10 s), +-5 %
