# Ride on an ISO 8608 class C road at 80 km/h (docs/full-vehicle.md): the three cars
# of wiring full_car_three on the same four-wheel road. Left and right tracks: independent
# seeded class C profiles (seeds 1 and 2; a simplification: measured tracks are coherent at long
# wavelengths, so independent tracks overstate the roll input there); each rear wheel runs on
# its front wheel's track delayed by wheelbase / speed = 2.888 m / 22.22 m/s = 0.129960 s (flat
# before). Metrics skip the first 2 s (the Wk filter's settling). Powers per corner and their
# sums: mean rates of E_elec.
name: full_car_iso8608_C
description: >-
  ISO 8608 class C road at 80 km/h, left/right seeds 1 and 2, rear wheels on the front tracks:
  passive full car, the car with four VGAs and with four direct-drive electromagnetic actuators
wiring: full_car_three
# The EM car's controller in its model-based mode (docs/full-vehicle.md, "Model-based ride control"):
# the LQR designed at initialisation for the EM actuator (f_act_ride 200 Hz, rho_ride 0.01) with the
# travel and tyre-load weights that vga_fmu.vehicle.ride_design.design_weights gives for 80 km/h
# (the parameters' defaults). The VGA car keeps the modal skyhook (k_att = 0): the model-based law
# buys it more seat Wk only for several kW and tyre load above passive (docs, "The frontier").
# The EM actuators with a winding for the 48 V bus (the same motor constant K_em / sqrt(R_em) = 100
# N/sqrt(W) as the default 100 V winding, which saturates at the bus under this law: class C, 80
# km/h, seat Wk 0.628 against 0.447 m/s2 with this one; docs/ride-control.md), the current loop
# re-tuned for 200 Hz (P_em = L_em 2 pi 200 Hz, I_em = R_em 2 pi 200 Hz).
# The VGA car's modal skyhook with the gain designed for 80 km/h
# (vga_fmu.vehicle.ride_design.skyhook_gain: the largest c_sky up to 2500 N.s/m that keeps travel
# and tyre load within the passive car's; the map's point function schedules it on the speed).
components:
  ctl: {parameters: {ride_model: false, c_sky: 2400.0}}
  em_ctl: {parameters: {ride_model: true}}
  em_FL: {parameters: &em48 {K_em: 50.0, R_em: 0.25, L_em: 2.5e-3, I_max_em: 80.0, P_em: 3.1416, I_em: 314.16}}
  em_FR: {parameters: *em48}
  em_RL: {parameters: *em48}
  em_RR: {parameters: *em48}
inputs:
  passive.z_r_FL: &FL
    iso8608: {class: C, speed_kmh: 80, duration: 12.0, seed: 1}
  passive.z_r_FR: &FR
    iso8608: {class: C, speed_kmh: 80, duration: 12.0, seed: 2}
  passive.z_r_RL: &RL
    iso8608: {class: C, speed_kmh: 80, duration: 12.0, seed: 1, delay: 0.129960000}
  passive.z_r_RR: &RR
    iso8608: {class: C, speed_kmh: 80, duration: 12.0, seed: 2, delay: 0.129960000}
  car.z_r_FL: *FL
  car.z_r_FR: *FR
  car.z_r_RL: *RL
  car.z_r_RR: *RR
  em_car.z_r_FL: *FL
  em_car.z_r_FR: *FR
  em_car.z_r_RL: *RL
  em_car.z_r_RR: *RR
  ctl.z_r_FL: *FL
  ctl.z_r_FR: *FR
  ctl.z_r_RL: *RL
  ctl.z_r_RR: *RR
  em_ctl.z_r_FL: *FL
  em_ctl.z_r_FR: *FR
  em_ctl.z_r_RL: *RL
  em_ctl.z_r_RR: *RR
simulation: {stop_time: 12.0, step: 1.0e-3}
record:
  interval: 1.0e-3
  variables: [passive.a_seat, car.a_seat, em_car.a_seat, passive.roll, passive.pitch,
              passive.roll_rate, passive.pitch_rate, car.roll, car.pitch, car.roll_rate,
              car.pitch_rate, em_car.roll, em_car.pitch, em_car.roll_rate, em_car.pitch_rate,
              passive.travel_FL, passive.travel_FR, passive.travel_RL, passive.travel_RR,
              car.travel_FL, car.travel_FR, car.travel_RL, car.travel_RR, em_car.travel_FL,
              em_car.travel_FR, em_car.travel_RL, em_car.travel_RR, passive.F_tyre_dyn_FL,
              passive.F_tyre_dyn_FR, passive.F_tyre_dyn_RL, passive.F_tyre_dyn_RR,
              car.F_tyre_dyn_FL, car.F_tyre_dyn_FR, car.F_tyre_dyn_RL, car.F_tyre_dyn_RR,
              em_car.F_tyre_dyn_FL, em_car.F_tyre_dyn_FR, em_car.F_tyre_dyn_RL,
              em_car.F_tyre_dyn_RR, vga_FL.P_elec, vga_FL.E_elec, vga_FL.F_act, vga_FL.gamma,
              vga_FR.P_elec, vga_FR.E_elec, vga_FR.F_act, vga_FR.gamma, vga_RL.P_elec,
              vga_RL.E_elec, vga_RL.F_act, vga_RL.gamma, vga_RR.P_elec, vga_RR.E_elec,
              vga_RR.F_act, vga_RR.gamma, em_FL.P_elec, em_FL.E_elec, em_FL.F_act, em_FL.I,
              em_FR.P_elec, em_FR.E_elec, em_FR.F_act, em_FR.I, em_RL.P_elec, em_RL.E_elec,
              em_RL.F_act, em_RL.I, em_RR.P_elec, em_RR.E_elec, em_RR.F_act, em_RR.I, ctl.F_ref_FL,
              ctl.F_ref_FR, ctl.F_ref_RL, ctl.F_ref_RR, car.z_r_FL, car.z_r_FR,
              vga_FL.E_bus, vga_FL.E_cu, vga_FL.E_fric, vga_FL.E_drive, vga_FL.E_dump,
              vga_FL.W_mech, vga_FL.E_kin, vga_FL.E_mag, vga_FL.E_spring, vga_FR.E_bus,
              vga_FR.E_cu, vga_FR.E_fric, vga_FR.E_drive, vga_FR.E_dump, vga_FR.W_mech,
              vga_FR.E_kin, vga_FR.E_mag, vga_FR.E_spring, vga_RL.E_bus, vga_RL.E_cu,
              vga_RL.E_fric, vga_RL.E_drive, vga_RL.E_dump, vga_RL.W_mech, vga_RL.E_kin,
              vga_RL.E_mag, vga_RL.E_spring, vga_RR.E_bus, vga_RR.E_cu, vga_RR.E_fric,
              vga_RR.E_drive, vga_RR.E_dump, vga_RR.W_mech, vga_RR.E_kin, vga_RR.E_mag,
              vga_RR.E_spring, em_FL.E_bus, em_FL.E_cu, em_FL.E_drive, em_FL.E_dump, em_FL.W_mech,
              em_FL.E_mag, em_FR.E_bus, em_FR.E_cu, em_FR.E_drive, em_FR.E_dump, em_FR.W_mech,
              em_FR.E_mag, em_RL.E_bus, em_RL.E_cu, em_RL.E_drive, em_RL.E_dump, em_RL.W_mech,
              em_RL.E_mag, em_RR.E_bus, em_RR.E_cu, em_RR.E_drive, em_RR.E_dump, em_RR.W_mech,
              em_RR.E_mag, vga_FL.P_bus, vga_FR.P_bus, vga_RL.P_bus, vga_RR.P_bus, em_FL.P_bus,
              em_FR.P_bus, em_RL.P_bus, em_RR.P_bus]
summary:
  seat_wk_rms_passive: {rms_wk: passive.a_seat, from: 2.0}
  seat_wk_rms_active: {rms_wk: car.a_seat, from: 2.0}
  seat_wk_rms_em: {rms_wk: em_car.a_seat, from: 2.0}
  seat_acc_rms_passive: {rms: passive.a_seat, from: 2.0}
  seat_acc_rms_active: {rms: car.a_seat, from: 2.0}
  seat_acc_rms_em: {rms: em_car.a_seat, from: 2.0}
  roll_rate_rms_passive: {rms: passive.roll_rate, from: 2.0}
  roll_rate_rms_active: {rms: car.roll_rate, from: 2.0}
  roll_rate_rms_em: {rms: em_car.roll_rate, from: 2.0}
  pitch_rate_rms_passive: {rms: passive.pitch_rate, from: 2.0}
  pitch_rate_rms_active: {rms: car.pitch_rate, from: 2.0}
  pitch_rate_rms_em: {rms: em_car.pitch_rate, from: 2.0}
  travel_rms_FL_passive: {rms: passive.travel_FL, from: 2.0}
  travel_rms_FL_active: {rms: car.travel_FL, from: 2.0}
  travel_rms_FL_em: {rms: em_car.travel_FL, from: 2.0}
  travel_rms_RR_passive: {rms: passive.travel_RR, from: 2.0}
  travel_rms_RR_active: {rms: car.travel_RR, from: 2.0}
  travel_rms_RR_em: {rms: em_car.travel_RR, from: 2.0}
  travel_peak_FL_passive: {max_abs: passive.travel_FL, from: 2.0}
  travel_peak_FL_active: {max_abs: car.travel_FL, from: 2.0}
  travel_peak_FL_em: {max_abs: em_car.travel_FL, from: 2.0}
  travel_peak_RR_passive: {max_abs: passive.travel_RR, from: 2.0}
  travel_peak_RR_active: {max_abs: car.travel_RR, from: 2.0}
  travel_peak_RR_em: {max_abs: em_car.travel_RR, from: 2.0}
  tyre_load_rms_FL_passive: {rms: passive.F_tyre_dyn_FL, from: 2.0, divide_by: "(passive.m_body / 4 + passive.m_u) * passive.g", unit: "1"}
  tyre_load_rms_FL_active: {rms: car.F_tyre_dyn_FL, from: 2.0, divide_by: "(car.m_body / 4 + car.m_u) * car.g", unit: "1"}
  tyre_load_rms_FL_em: {rms: em_car.F_tyre_dyn_FL, from: 2.0, divide_by: "(em_car.m_body / 4 + em_car.m_u) * em_car.g", unit: "1"}
  tyre_load_rms_RR_passive: {rms: passive.F_tyre_dyn_RR, from: 2.0, divide_by: "(passive.m_body / 4 + passive.m_u) * passive.g", unit: "1"}
  tyre_load_rms_RR_active: {rms: car.F_tyre_dyn_RR, from: 2.0, divide_by: "(car.m_body / 4 + car.m_u) * car.g", unit: "1"}
  tyre_load_rms_RR_em: {rms: em_car.F_tyre_dyn_RR, from: 2.0, divide_by: "(em_car.m_body / 4 + em_car.m_u) * em_car.g", unit: "1"}
  vga_power_mean: {mean_rate: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}, from: 2.0, to: 12.0}
  em_power_mean: {mean_rate: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}, from: 2.0, to: 12.0}
  vga_power_FL: {mean_rate: vga_FL.E_elec, from: 2.0, to: 12.0}
  vga_power_FR: {mean_rate: vga_FR.E_elec, from: 2.0, to: 12.0}
  vga_power_RL: {mean_rate: vga_RL.E_elec, from: 2.0, to: 12.0}
  vga_power_RR: {mean_rate: vga_RR.E_elec, from: 2.0, to: 12.0}
  em_power_FL: {mean_rate: em_FL.E_elec, from: 2.0, to: 12.0}
  em_power_FR: {mean_rate: em_FR.E_elec, from: 2.0, to: 12.0}
  em_power_RL: {mean_rate: em_RL.E_elec, from: 2.0, to: 12.0}
  em_power_RR: {mean_rate: em_RR.E_elec, from: 2.0, to: 12.0}
  vga_bus_power_FL: {mean_rate: vga_FL.E_bus, from: 2.0, to: 12.0}
  vga_bus_power_FR: {mean_rate: vga_FR.E_bus, from: 2.0, to: 12.0}
  vga_bus_power_RL: {mean_rate: vga_RL.E_bus, from: 2.0, to: 12.0}
  vga_bus_power_RR: {mean_rate: vga_RR.E_bus, from: 2.0, to: 12.0}
  em_bus_power_FL: {mean_rate: em_FL.E_bus, from: 2.0, to: 12.0}
  em_bus_power_FR: {mean_rate: em_FR.E_bus, from: 2.0, to: 12.0}
  em_bus_power_RL: {mean_rate: em_RL.E_bus, from: 2.0, to: 12.0}
  em_bus_power_RR: {mean_rate: em_RR.E_bus, from: 2.0, to: 12.0}
  vga_energy: {delta: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}}
  em_energy: {delta: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}}
  # bus power (headline: what the 48 V bus pays, drive losses included) beside the terminal power above
  vga_bus_power_mean: {mean_rate: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}, from: 2.0, to: 12.0}
  em_bus_power_mean: {mean_rate: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}, from: 2.0, to: 12.0}
  vga_bus_energy: {delta: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}}
  em_bus_energy: {delta: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}}
  # energy audit (A1) of the four actuators from 2.0 s: terms [J], residual, closure
  vga_energy_split: {energy_split: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}, from: 2.0}
  em_energy_split: {energy_split: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}, from: 2.0}
plots:
  - file: iso8608_C_attitude.png
    title: "ISO 8608 class C, 80 km/h: roll and pitch, passive vs VGA vs EM"
    panels:
      - {y: [passive.roll, car.roll, em_car.roll], labels: [passive, VGA, EM], ylabel: "roll [mrad]", floor: 1.0e-3}
      - {y: [passive.pitch, car.pitch, em_car.pitch], labels: [passive, VGA, EM], ylabel: "pitch [mrad]", floor: 1.0e-3}
  - file: iso8608_C_power.png
    title: "ISO 8608 class C, 80 km/h: electrical power per corner (mean over each 1 ms step; the means per corner: iso8608_C_energy.png)"
    panels:
      - {y: [vga_FL.P_elec, vga_FR.P_elec, vga_RL.P_elec, vga_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "VGA power [W]", title: VGA, window: [6.0, 7.0]}
      - {y: [em_FL.P_elec, em_FR.P_elec, em_RL.P_elec, em_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "EM power [W]", title: "EM (negative: regenerated)", window: [6.0, 7.0]}
  - file: iso8608_C_energy.png
    title: "ISO 8608 class C, 80 km/h: energy per corner, VGA vs EM"
    panels:
      - {y: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec, em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec], bars: delta, labels: [VGA FL, VGA FR, VGA RL, VGA RR, EM FL, EM FR, EM RL, EM RR], ylabel: "energy [J]"}
  - file: iso8608_C_ride.png
    title: "ISO 8608 class C, 80 km/h: seat acceleration, front-left travel and tyre load (RMS and PSD over 2-12 s)"
    columns: 3
    panels:
      - {y: [passive.a_seat, car.a_seat, em_car.a_seat], labels: [passive, VGA, EM], ylabel: "seat acceleration [m/s2]", window: [6.0, 8.0]}
      - {y: [passive.a_seat, car.a_seat, em_car.a_seat], labels: [passive, VGA, EM], ylabel: "seat acceleration [m/s2]", show: psd, from: 2.0, fmax: 30.0}
      - {y: [passive.a_seat, car.a_seat, em_car.a_seat], labels: [passive, VGA, EM], ylabel: "seat acceleration [m/s2]", show: running_wk_rms, from: 2.0}
      - {y: [passive.travel_FL, car.travel_FL, em_car.travel_FL], labels: [passive, VGA, EM], ylabel: "travel FL [mm]", show: running_rms, from: 2.0}
      - {y: [passive.F_tyre_dyn_FL, car.F_tyre_dyn_FL, em_car.F_tyre_dyn_FL], labels: [passive, VGA, EM], ylabel: "dynamic tyre load FL [N]", show: running_rms, from: 2.0}
  - file: iso8608_C_energy_split.png
    title: "ISO 8608 C, 80 km/h: bus energy by term"
    panels:
      - {y: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus, em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus], bars: energy_split, labels: [VGA, VGA, VGA, VGA, EM, EM, EM, EM]}
# What this run must show (vga-fmu run / vga-fmu test exit 1 otherwise): both active cars improve
# on the passive car on the same seeded road, the EM car's model-based law by a third. Measured
# with the direct backend (the two backends agree: tests/test_full_car_scenarios.py); each reason
# gives the value, the margin and why.
expect:
  seat_wk_rms_active:
    max: 0.68
    reason: >-
      0.657 m/s2 measured (the skyhook VGA car, k_att = 0, c_sky 2400 N.s/m): 3.5 % margin, and below
      the passive car's 0.701 m/s2
  seat_acc_rms_active:
    max: 0.80
    reason: 0.726 m/s2 measured, 10 % margin, and below the passive car's 0.897 m/s2
  roll_rate_rms_active:
    max: 0.09
    reason: 0.0770 rad/s measured, 17 % margin, and below the passive car's 0.124 rad/s
  travel_rms_FL_active:
    max: 0.0105
    reason: 9.52 mm measured, 10 % margin, and below the passive car's 10.7 mm
  seat_wk_rms_em:
    max: 0.48
    reason: >-
      0.458 m/s2 measured (the EM car's LQR with the winding for 48 V, -35 % against the passive
      car's 0.701 m/s2): 5 % margin, below passive. The default 100 V winding saturates at the
      48 V bus under this law (0.628 m/s2, docs/ride-control.md)
  travel_rms_FL_em:
    max: 0.0107
    reason: 9.61 mm measured, at most the passive car's 10.7 mm (10 % margin)
  tyre_load_rms_FL_em:
    max: 0.226
    reason: 0.2073 measured, at most the passive car's 0.2261 (8 % margin)
  tyre_load_rms_RR_em:
    max: 0.218
    reason: 0.1541 measured, at most the passive car's 0.2185
  em_bus_power_mean:
    value: 654.5
    rel_tol: 0.05
    reason: >-
      654.5 W measured at the 48 V bus for four corners over 10 s (mostly the copper loss of
      1.5 kN RMS per corner), +-5 %
  vga_bus_power_mean:
    value: 327.6
    rel_tol: 0.05
    reason: 327.6 W measured at the 48 V bus for four corners over 10 s (309.7 W at the terminals), +-5 %
  vga_power_mean:
    value: 309.7
    rel_tol: 0.05
    reason: 309.7 W measured at the terminals for four corners (from E_elec over 10 s), +-5 %
