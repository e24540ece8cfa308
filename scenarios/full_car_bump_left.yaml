# A 50 mm speed bump under the left wheels only at 30 km/h (docs/full-vehicle.md,
# section 5): the three cars of wiring full_car_three. Raised-cosine bump, 0.5 m long, starting 5 m
# down the road under the front left wheel; the rear left wheel meets it wheelbase / speed =
# 2.888 m / 8.333 m/s = 0.34656 s later (the road signal's delay); the right wheels stay on a
# flat road, so the car rolls and pitches.
name: full_car_bump_left
description: >-
  50 mm bump under the left wheels at 30 km/h: passive full car, the car with four VGAs and the
  car with four direct-drive electromagnetic actuators (same controller)
wiring: full_car_three
inputs:
  passive.z_r_FL: &FL
    bump: {height: 0.05, length: 0.5, x0: 5.0, speed_kmh: 30}
  passive.z_r_RL: &RL
    bump: {height: 0.05, length: 0.5, x0: 5.0, speed_kmh: 30, delay: 0.346560000}
  car.z_r_FL: *FL
  car.z_r_RL: *RL
  em_car.z_r_FL: *FL
  em_car.z_r_RL: *RL
simulation: {stop_time: 3.0, step: 1.0e-3}
record:
  interval: 1.0e-3
  variables: [passive.roll, passive.pitch, passive.roll_rate, passive.a_seat, passive.travel_FL,
              passive.F_tyre_dyn_FL, car.roll, car.pitch, car.roll_rate, car.a_seat, car.travel_FL,
              car.F_tyre_dyn_FL, em_car.roll, em_car.pitch, em_car.roll_rate, em_car.a_seat,
              em_car.travel_FL, em_car.F_tyre_dyn_FL, vga_FL.P_elec, vga_FL.E_elec, vga_FR.P_elec,
              vga_FR.E_elec, vga_RL.P_elec, vga_RL.E_elec, vga_RR.P_elec, vga_RR.E_elec,
              em_FL.P_elec, em_FL.E_elec, em_FR.P_elec, em_FR.E_elec, em_RL.P_elec, em_RL.E_elec,
              em_RR.P_elec, em_RR.E_elec, car.z_r_FL, car.z_r_RL]
summary:
  roll_peak_passive: {max_abs: passive.roll}
  roll_peak_active: {max_abs: car.roll}
  roll_peak_em: {max_abs: em_car.roll}
  roll_rate_peak_passive: {max_abs: passive.roll_rate}
  roll_rate_peak_active: {max_abs: car.roll_rate}
  roll_rate_peak_em: {max_abs: em_car.roll_rate}
  seat_acc_peak_passive: {max_abs: passive.a_seat}
  seat_acc_peak_active: {max_abs: car.a_seat}
  seat_acc_peak_em: {max_abs: em_car.a_seat}
  tyre_load_peak_FL_passive: {max_abs: passive.F_tyre_dyn_FL, divide_by: "(passive.m_body / 4 + passive.m_u) * passive.g", unit: "1"}
  tyre_load_peak_FL_active: {max_abs: car.F_tyre_dyn_FL, divide_by: "(car.m_body / 4 + car.m_u) * car.g", unit: "1"}
  tyre_load_peak_FL_em: {max_abs: em_car.F_tyre_dyn_FL, divide_by: "(em_car.m_body / 4 + em_car.m_u) * em_car.g", unit: "1"}
  vga_energy: {delta: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}}
  em_energy: {delta: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}}
plots:
  - file: bump_left_attitude.png
    title: "50 mm bump, left wheels, 30 km/h: roll and pitch, passive vs VGA vs EM"
    panels:
      - {y: [passive.roll, car.roll, em_car.roll], labels: [passive, VGA, EM], ylabel: "roll [mrad]", floor: 1.0e-3}
      - {y: [passive.pitch, car.pitch, em_car.pitch], labels: [passive, VGA, EM], ylabel: "pitch [mrad]", floor: 1.0e-3}
      - {y: [passive.a_seat, car.a_seat, em_car.a_seat], labels: [passive, VGA, EM], ylabel: "seat acceleration [m/s2]"}
  - file: bump_left_power.png
    title: "50 mm bump, left wheels, 30 km/h: electrical power per corner"
    panels:
      - {y: [vga_FL.P_elec, vga_FR.P_elec, vga_RL.P_elec, vga_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "VGA power [W]", title: VGA, window: [0.5, 1.5]}
      - {y: [em_FL.P_elec, em_FR.P_elec, em_RL.P_elec, em_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "EM power [W]", title: "EM (negative: regenerated)", window: [0.5, 1.5]}
      - {y: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec, em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec], bars: delta, labels: [VGA FL, VGA FR, VGA RL, VGA RR, EM FL, EM FR, EM RL, EM RR], ylabel: "energy [J]"}
# What this run must show (vga-fmu run / vga-fmu test exit 1 otherwise). Measured with the fmu
# backend as shipped; each reason gives the value, the margin and why.
expect:
  roll_peak_active:
    max: 0.0065
    reason: 6.13 mrad measured, 6 % margin, about the passive car's 6.47 mrad (not worse)
  seat_acc_peak_active:
    max: 6.5
    reason: 5.59 m/s2 measured (the passive car's 5.29, the EM actuator's 9.44), 16 % margin
  tyre_load_peak_FL_active:
    max: 2.6
    reason: 2.363 x the static load measured at the bump (the passive car's 2.367), 10 % margin
  vga_energy:
    value: 346.4
    rel_tol: 0.05
    reason: >-
      346.4 J measured over the whole run (four corners; k_att = 0: the arms follow the bump
      instead of a travel stiffness), +-5 %
