# Three cars side by side for the comparisons of docs/full-vehicle.md: the same
# FullCar (a) `passive`: actuator forces held at the static load m_l g (springs, dampers and
# anti-roll bars only); (b) `car` with four VGAs (`vga_FL` .. `vga_RR`, VgaActuator) under
# the full-car controller `ctl`, as wiring full_car; (c) `em_car` with four direct-drive
# electromagnetic actuators (`em_FL` .. `em_RR`, EmActuator: the back EMF from each
# corner's travel rate) under the same controller `em_ctl`. Open inputs (defaults: a flat
# road, no manoeuvre): <car>.z_r_FL .. z_r_RR, <car>.a_x, <car>.a_y for the three cars,
# and ctl.a_x, ctl.a_y, em_ctl.a_x, em_ctl.a_y.
description: >-
  Passive full car beside the same car with four VGAs and with four direct-drive
  electromagnetic actuators, each active car under the full-car suspension control (C1)-(C6)
components:
  passive: {fmu: FullCar}
  car: {fmu: FullCar}
  ctl: {fmu: FullCarController}
  vga_FL: {fmu: VgaActuator}
  vga_FR: {fmu: VgaActuator}
  vga_RL: {fmu: VgaActuator}
  vga_RR: {fmu: VgaActuator}
  em_car: {fmu: FullCar}
  em_ctl: {fmu: FullCarController}
  em_FL: {fmu: EmActuator}
  em_FR: {fmu: EmActuator}
  em_RL: {fmu: EmActuator}
  em_RR: {fmu: EmActuator}
connections:
  - {from: car.v_z, to: ctl.v_z}
  - {from: car.pitch_rate, to: ctl.pitch_rate}
  - {from: car.roll_rate, to: ctl.roll_rate}
  - {from: car.travel_FL, to: ctl.travel_FL}
  - {from: car.travel_FR, to: ctl.travel_FR}
  - {from: car.travel_RL, to: ctl.travel_RL}
  - {from: car.travel_RR, to: ctl.travel_RR}
  - {from: car.travel_rate_FL, to: ctl.travel_rate_FL}
  - {from: car.travel_rate_FR, to: ctl.travel_rate_FR}
  - {from: car.travel_rate_RL, to: ctl.travel_rate_RL}
  - {from: car.travel_rate_RR, to: ctl.travel_rate_RR}
  - {from: car.z, to: ctl.z}
  - {from: car.pitch, to: ctl.pitch}
  - {from: car.roll, to: ctl.roll}
  - {from: car.alpha_FL, to: vga_FL.alpha}
  - {from: ctl.F_ref_FL, to: vga_FL.F_ref}
  - {from: vga_FL.F_act, to: car.F_act_FL}
  - {from: car.alpha_FR, to: vga_FR.alpha}
  - {from: ctl.F_ref_FR, to: vga_FR.F_ref}
  - {from: vga_FR.F_act, to: car.F_act_FR}
  - {from: car.alpha_RL, to: vga_RL.alpha}
  - {from: ctl.F_ref_RL, to: vga_RL.F_ref}
  - {from: vga_RL.F_act, to: car.F_act_RL}
  - {from: car.alpha_RR, to: vga_RR.alpha}
  - {from: ctl.F_ref_RR, to: vga_RR.F_ref}
  - {from: vga_RR.F_act, to: car.F_act_RR}
  - {from: em_car.v_z, to: em_ctl.v_z}
  - {from: em_car.pitch_rate, to: em_ctl.pitch_rate}
  - {from: em_car.roll_rate, to: em_ctl.roll_rate}
  - {from: em_car.travel_FL, to: em_ctl.travel_FL}
  - {from: em_car.travel_FR, to: em_ctl.travel_FR}
  - {from: em_car.travel_RL, to: em_ctl.travel_RL}
  - {from: em_car.travel_RR, to: em_ctl.travel_RR}
  - {from: em_car.travel_rate_FL, to: em_ctl.travel_rate_FL}
  - {from: em_car.travel_rate_FR, to: em_ctl.travel_rate_FR}
  - {from: em_car.travel_rate_RL, to: em_ctl.travel_rate_RL}
  - {from: em_car.travel_rate_RR, to: em_ctl.travel_rate_RR}
  - {from: em_car.z, to: em_ctl.z}
  - {from: em_car.pitch, to: em_ctl.pitch}
  - {from: em_car.roll, to: em_ctl.roll}
  - {from: em_car.travel_rate_FL, to: em_FL.travel_rate}
  - {from: em_ctl.F_ref_FL, to: em_FL.F_ref}
  - {from: em_FL.F_act, to: em_car.F_act_FL}
  - {from: em_car.travel_rate_FR, to: em_FR.travel_rate}
  - {from: em_ctl.F_ref_FR, to: em_FR.F_ref}
  - {from: em_FR.F_act, to: em_car.F_act_FR}
  - {from: em_car.travel_rate_RL, to: em_RL.travel_rate}
  - {from: em_ctl.F_ref_RL, to: em_RL.F_ref}
  - {from: em_RL.F_act, to: em_car.F_act_RL}
  - {from: em_car.travel_rate_RR, to: em_RR.travel_rate}
  - {from: em_ctl.F_ref_RR, to: em_RR.F_ref}
  - {from: em_RR.F_act, to: em_car.F_act_RR}
inputs:
  passive.z_r_FL: 0.0
  passive.z_r_FR: 0.0
  passive.z_r_RL: 0.0
  passive.z_r_RR: 0.0
  passive.a_x: 0.0
  passive.a_y: 0.0
  car.z_r_FL: 0.0
  car.z_r_FR: 0.0
  car.z_r_RL: 0.0
  car.z_r_RR: 0.0
  car.a_x: 0.0
  car.a_y: 0.0
  em_car.z_r_FL: 0.0
  em_car.z_r_FR: 0.0
  em_car.z_r_RL: 0.0
  em_car.z_r_RR: 0.0
  em_car.a_x: 0.0
  em_car.a_y: 0.0
  ctl.a_x: 0.0
  ctl.a_y: 0.0
  ctl.z_r_FL: 0.0              # the road under the wheel (model mode: tyre deflection)
  ctl.z_r_FR: 0.0              # the road under the wheel (model mode: tyre deflection)
  ctl.z_r_RL: 0.0              # the road under the wheel (model mode: tyre deflection)
  ctl.z_r_RR: 0.0              # the road under the wheel (model mode: tyre deflection)
  em_ctl.a_x: 0.0
  em_ctl.a_y: 0.0
  em_ctl.z_r_FL: 0.0              # the road under the wheel (model mode: tyre deflection)
  em_ctl.z_r_FR: 0.0              # the road under the wheel (model mode: tyre deflection)
  em_ctl.z_r_RL: 0.0              # the road under the wheel (model mode: tyre deflection)
  em_ctl.z_r_RR: 0.0              # the road under the wheel (model mode: tyre deflection)
  passive.F_act_FL: 3433.5            # m_l g, held
  passive.F_act_FR: 3433.5            # m_l g, held
  passive.F_act_RL: 3433.5            # m_l g, held
  passive.F_act_RR: 3433.5            # m_l g, held
