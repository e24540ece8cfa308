# Braking at 0.6 g from 80 km/h to standstill (docs/full-vehicle.md): the three cars
# of wiring full_car_three on a flat road. Longitudinal acceleration (forward positive): 0 until
# 1 s, ramped linearly to -0.6 g = -5.886 m/s2 at 1.5 s, held until 4.9 s, ramped back to 0 at
# 5.1 s (the stop: 0.5 x 0.5 + 3.4 + 0.5 x 0.2 s at 0.6 g take 22.1 m/s of the 22.2 m/s =
# 80 km/h), run to 8 s. Steady values: means over 2.5 s .. 4.5 s of the hold.
name: full_car_braking
description: >-
  0.6 g braking from 80 km/h on a flat road: passive full car, the car with four VGAs and the car
  with four direct-drive electromagnetic actuators (same controller)
wiring: full_car_three
inputs:
  passive.a_x: &ax
    sum:
      - {ramp: {start: 1.0, stop: 1.5, from: 0.0, to: -5.886}}
      - {ramp: {start: 4.9, stop: 5.1, from: 0.0, to: 5.886}}
  car.a_x: *ax
  ctl.a_x: *ax
  em_car.a_x: *ax
  em_ctl.a_x: *ax
simulation: {stop_time: 8.0, step: 1.0e-3}
record:
  interval: 1.0e-3
  variables: [passive.roll, car.roll, em_car.roll, passive.pitch, car.pitch, em_car.pitch,
              vga_FL.P_elec, vga_FL.E_elec, vga_FL.F_act, vga_FL.gamma, vga_FR.P_elec,
              vga_FR.E_elec, vga_FR.F_act, vga_FR.gamma, vga_RL.P_elec, vga_RL.E_elec,
              vga_RL.F_act, vga_RL.gamma, vga_RR.P_elec, vga_RR.E_elec, vga_RR.F_act, vga_RR.gamma,
              em_FL.P_elec, em_FL.E_elec, em_FL.F_act, em_FL.I, em_FR.P_elec, em_FR.E_elec,
              em_FR.F_act, em_FR.I, em_RL.P_elec, em_RL.E_elec, em_RL.F_act, em_RL.I, em_RR.P_elec,
              em_RR.E_elec, em_RR.F_act, em_RR.I, ctl.F_ref_FL, ctl.F_ref_FR, ctl.F_ref_RL,
              ctl.F_ref_RR, car.alpha_FL, car.alpha_FR, car.alpha_RL, car.alpha_RR, car.travel_FL,
              car.travel_FR, car.travel_RL, car.travel_RR, passive.travel_FL, passive.travel_FR,
              passive.travel_RL, passive.travel_RR, car.a_x,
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
  pitch_steady_passive: {mean: passive.pitch, from: 2.5, to: 4.5}
  pitch_steady_active: {mean: car.pitch, from: 2.5, to: 4.5}
  pitch_steady_em: {mean: em_car.pitch, from: 2.5, to: 4.5}
  pitch_peak_passive: {max_abs: passive.pitch}
  pitch_peak_active: {max_abs: car.pitch}
  pitch_peak_em: {max_abs: em_car.pitch}
  pitch_rebound_passive: {min: passive.pitch, from: 5.0}
  pitch_rebound_active: {min: car.pitch, from: 5.0}
  travel_steady_passive_FL: {mean: passive.travel_FL, from: 2.5, to: 4.5}
  travel_steady_active_FL: {mean: car.travel_FL, from: 2.5, to: 4.5}
  vga_power_mean: {mean_rate: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}, from: 2.5, to: 4.5}
  em_power_mean: {mean_rate: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}, from: 2.5, to: 4.5}
  vga_power_FL: {mean_rate: vga_FL.E_elec, from: 2.5, to: 4.5}
  vga_power_FR: {mean_rate: vga_FR.E_elec, from: 2.5, to: 4.5}
  vga_power_RL: {mean_rate: vga_RL.E_elec, from: 2.5, to: 4.5}
  vga_power_RR: {mean_rate: vga_RR.E_elec, from: 2.5, to: 4.5}
  em_power_FL: {mean_rate: em_FL.E_elec, from: 2.5, to: 4.5}
  em_power_FR: {mean_rate: em_FR.E_elec, from: 2.5, to: 4.5}
  em_power_RL: {mean_rate: em_RL.E_elec, from: 2.5, to: 4.5}
  em_power_RR: {mean_rate: em_RR.E_elec, from: 2.5, to: 4.5}
  vga_energy: {delta: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}}
  em_energy: {delta: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}}
  # bus power (headline: what the 48 V bus pays, drive losses included) beside the terminal power above
  vga_bus_power_mean: {mean_rate: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}, from: 2.5, to: 4.5}
  em_bus_power_mean: {mean_rate: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}, from: 2.5, to: 4.5}
  vga_bus_energy: {delta: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}}
  em_bus_energy: {delta: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}}
  # energy audit (A1) of the four actuators over the manoeuvre: terms [J], residual, closure
  vga_energy_split: {energy_split: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}}
  em_energy_split: {energy_split: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}}
plots:
  - file: braking_attitude.png
    title: "0.6 g braking: roll and pitch, passive vs VGA vs EM"
    panels:
      - {y: [passive.roll, car.roll, em_car.roll], labels: [passive, VGA, EM], ylabel: "roll [mrad]", floor: 1.0e-3}
      - {y: [passive.pitch, car.pitch, em_car.pitch], labels: [passive, VGA, EM], ylabel: "pitch [mrad]", floor: 1.0e-3}
  - file: braking_power.png
    title: "0.6 g braking: electrical power per corner (mean over each 1 ms step)"
    panels:
      - {y: [vga_FL.P_elec, vga_FR.P_elec, vga_RL.P_elec, vga_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "VGA power [W]", title: "VGA", yscale: clipped}
      - {y: [em_FL.P_elec, em_FR.P_elec, em_RL.P_elec, em_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "EM power [W]", title: "EM"}
  - file: braking_energy.png
    title: "0.6 g braking: energy per corner, VGA vs EM"
    panels:
      - {y: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec, em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec], bars: delta, labels: [VGA FL, VGA FR, VGA RL, VGA RR, EM FL, EM FR, EM RL, EM RR], ylabel: "energy [J]"}
  - file: braking_energy_split.png
    title: "0.6 g braking: bus energy by term"
    panels:
      - {y: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus, em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus], bars: energy_split, labels: [VGA, VGA, VGA, VGA, EM, EM, EM, EM]}
# What this run must show (vga-fmu run / vga-fmu test exit 1 otherwise): the four VGA corners
# hold the pitch at a fraction of the passive car's for little power. Measured with the fmu
# backend as shipped; each reason gives the value, the margin and why.
expect:
  pitch_steady_active:
    max: 0.0035
    reason: 2.79 mrad measured while braking, 25 % margin, against the passive car's 25.5 mrad (9 x less)
  pitch_peak_active:
    max: 0.004
    reason: 3.07 mrad measured, 30 % margin, against the passive car's 31.0 mrad
  vga_bus_power_mean:
    max: 6.5
    reason: >-
      5.24 W measured at the 48 V bus for four corners holding the pitch with the VGA's hold (1.08 W
      at the terminals, the drives' idle and switching losses on top), 24 % margin; the EM car takes 167 W
  vga_power_mean:
    max: 1.5
    reason: 1.08 W measured at the terminals for four corners holding the pitch (the hold on), 39 % margin
  em_bus_power_mean:
    value: 166.7
    rel_tol: 0.05
    reason: 166.7 W measured at the bus (the direct-drive comparison holding the same forces), +-5 %
  vga_energy:
    value: 110.9
    rel_tol: 0.05
    reason: >-
      110.9 J measured at the terminals over the whole run (four corners, the hold on; attitude by
      the feed-forward and the integral, k_att = 0), +-5 %
