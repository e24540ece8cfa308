# Steady cornering at 0.5 g (docs/full-vehicle.md): three cars on a flat road
# (wiring full_car_three): passive, with four VGAs, with four direct-drive electromagnetic
# actuators, the two active cars under the same controller (feed-forward of m h a_y, attitude
# integrals). Lateral acceleration (to the left, a left turn): 0 until 1 s, ramped linearly to
# 0.5 g = 4.905 m/s2 at 2 s, held until 7 s (5 s), ramped out to 0 at 8 s, run to 10 s. The
# steady values are means over 3 s .. 7 s (4 s of the hold, 1 s after the ramp). Powers: the
# sum over the four actuators of the mean rate of E_elec (exact, not the sampled P_elec);
# energies over the whole manoeuvre.
name: full_car_cornering
description: >-
  0.5 g steady cornering on a flat road: passive full car, the car with four VGAs and the car
  with four direct-drive electromagnetic actuators (same controller)
wiring: full_car_three
inputs:
  passive.a_y: &ay
    sum:
      - {ramp: {start: 1.0, stop: 2.0, from: 0.0, to: 4.905}}
      - {ramp: {start: 7.0, stop: 8.0, from: 0.0, to: -4.905}}
  car.a_y: *ay
  ctl.a_y: *ay
  em_car.a_y: *ay
  em_ctl.a_y: *ay
simulation: {stop_time: 10.0, step: 1.0e-3}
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
              passive.travel_RL, passive.travel_RR, car.a_y,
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
  roll_steady_passive: {mean: passive.roll, from: 3.0, to: 7.0}
  roll_steady_active: {mean: car.roll, from: 3.0, to: 7.0}
  roll_steady_em: {mean: em_car.roll, from: 3.0, to: 7.0}
  roll_peak_passive: {max_abs: passive.roll}
  roll_peak_active: {max_abs: car.roll}
  roll_peak_em: {max_abs: em_car.roll}
  alpha_steady_FL: {mean: car.alpha_FL, from: 3.0, to: 7.0}
  travel_steady_passive_FL: {mean: passive.travel_FL, from: 3.0, to: 7.0}
  travel_steady_active_FL: {mean: car.travel_FL, from: 3.0, to: 7.0}
  F_ref_steady_FL: {mean: ctl.F_ref_FL, from: 3.0, to: 7.0}
  vga_power_mean: {mean_rate: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}, from: 3.0, to: 7.0}
  em_power_mean: {mean_rate: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}, from: 3.0, to: 7.0}
  vga_power_FL: {mean_rate: vga_FL.E_elec, from: 3.0, to: 7.0}
  vga_power_FR: {mean_rate: vga_FR.E_elec, from: 3.0, to: 7.0}
  vga_power_RL: {mean_rate: vga_RL.E_elec, from: 3.0, to: 7.0}
  vga_power_RR: {mean_rate: vga_RR.E_elec, from: 3.0, to: 7.0}
  em_power_FL: {mean_rate: em_FL.E_elec, from: 3.0, to: 7.0}
  em_power_FR: {mean_rate: em_FR.E_elec, from: 3.0, to: 7.0}
  em_power_RL: {mean_rate: em_RL.E_elec, from: 3.0, to: 7.0}
  em_power_RR: {mean_rate: em_RR.E_elec, from: 3.0, to: 7.0}
  vga_energy: {delta: {sum: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec]}}
  em_energy: {delta: {sum: [em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec]}}
  # bus power (headline: what the 48 V bus pays, drive losses included) beside the terminal power above
  vga_bus_power_mean: {mean_rate: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}, from: 3.0, to: 7.0}
  em_bus_power_mean: {mean_rate: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}, from: 3.0, to: 7.0}
  vga_bus_energy: {delta: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}}
  em_bus_energy: {delta: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}}
  # energy audit (A1) of the four actuators over the manoeuvre: terms [J], residual, closure
  vga_energy_split: {energy_split: {sum: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus]}}
  em_energy_split: {energy_split: {sum: [em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus]}}
plots:
  - file: cornering_attitude.png
    title: "0.5 g cornering: roll and pitch, passive vs VGA vs EM"
    panels:
      - {y: [passive.roll, car.roll, em_car.roll], labels: [passive, VGA, EM], ylabel: "roll [mrad]", floor: 1.0e-3}
      - {y: [passive.pitch, car.pitch, em_car.pitch], labels: [passive, VGA, EM], ylabel: "pitch [mrad]", floor: 1.0e-3}
  - file: cornering_power.png
    title: "0.5 g cornering: electrical power per corner (mean over each 1 ms step)"
    panels:
      - {y: [vga_FL.P_elec, vga_FR.P_elec, vga_RL.P_elec, vga_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "VGA power [W]", title: "VGA", yscale: clipped}
      - {y: [em_FL.P_elec, em_FR.P_elec, em_RL.P_elec, em_RR.P_elec], labels: [FL, FR, RL, RR], ylabel: "EM power [W]", title: "EM"}
  - file: cornering_energy.png
    title: "0.5 g cornering: energy per corner, VGA vs EM"
    panels:
      - {y: [vga_FL.E_elec, vga_FR.E_elec, vga_RL.E_elec, vga_RR.E_elec, em_FL.E_elec, em_FR.E_elec, em_RL.E_elec, em_RR.E_elec], bars: delta, labels: [VGA FL, VGA FR, VGA RL, VGA RR, EM FL, EM FR, EM RL, EM RR], ylabel: "energy [J]"}
  - file: cornering_lateral.png
    title: "0.5 g cornering: the manoeuvre and the VGA's wishbone angles"
    panels:
      - {y: [car.a_y], ylabel: "lateral acceleration [m/s2]"}
      - {y: [car.alpha_FL, car.alpha_FR, car.alpha_RL, car.alpha_RR], labels: [FL, FR, RL, RR], ylabel: "alpha [mrad]"}
  - file: cornering_energy_split.png
    title: "0.5 g cornering: bus energy by term"
    panels:
      - {y: [vga_FL.E_bus, vga_FR.E_bus, vga_RL.E_bus, vga_RR.E_bus, em_FL.E_bus, em_FR.E_bus, em_RL.E_bus, em_RR.E_bus], bars: energy_split, labels: [VGA, VGA, VGA, VGA, EM, EM, EM, EM]}
# What this run must show (vga-fmu run / vga-fmu test exit 1 otherwise): the four VGA corners
# hold the roll at a fraction of the passive car's for little power. Measured with the fmu
# backend as shipped; each reason gives the value, the margin and why.
expect:
  roll_steady_active:
    max: 0.0095
    reason: 7.89 mrad measured in the 0.5 g turn, 20 % margin, against the passive car's 40.9 mrad (5 x less)
  roll_peak_active:
    max: 0.010
    reason: 8.30 mrad measured, 20 % margin, against the passive car's 43.0 mrad
  travel_steady_active_FL:
    value: 0.0
    abs_tol: 0.0005
    reason: >-
      0.24 mm measured: the controller holds the inside front corner at its ride height (the
      passive car's travels 25 mm); +-0.5 mm
  F_ref_steady_FL:
    value: 2376.1
    rel_tol: 0.02
    reason: >-
      2376.1 N measured, the force the controller asks of the front left corner in the steady
      turn (F_nom less the share of m (h - h_rc) a_y), +-2 %
  vga_bus_power_mean:
    max: 6.8
    reason: >-
      5.45 W measured at the 48 V bus for four corners holding the roll with the VGA's hold (the
      four drives' 1 W idle loss and 1.25 W at the terminals), 25 % margin; the EM car takes 455 W
  vga_power_mean:
    max: 1.6
    reason: >-
      1.25 W measured at the terminals for four corners holding the roll: the hold lets the
      reductor's stiction hold the arms while the attitude integral (k_att = 0) is steady, and
      lets go while it corrects (16 W without the hold); 28 % margin
  em_bus_power_mean:
    value: 454.9
    rel_tol: 0.05
    reason: 454.9 W measured at the bus, the copper loss of the roll moment through the suspension, +-5 %
