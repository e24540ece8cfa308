# The full car with a VGA at each corner (docs/full-vehicle.md): the 7-DOF
# FullCar, four VgaActuator instances vga_FL .. vga_RR on the corners' wishbones (alpha
# from each corner's travel) and the FullCarController (modal skyhook, levelling, attitude
# control with the load-transfer feed-forward). Open inputs, all defaulting to 0 here (a
# flat road, no manoeuvre): car.z_r_FL .. car.z_r_RR (m), car.a_x, car.a_y and
# ctl.a_x, ctl.a_y (m/s2: the controller's feed-forward reads the same accelerations).
description: >-
  Full car (F1)-(F11) with four VGAs (VgaActuator, eqs. (4)-(34)) under the full-car
  suspension control (C1)-(C6)
components:
  car: {fmu: FullCar}
  ctl: {fmu: FullCarController}
  vga_FL: {fmu: VgaActuator}
  vga_FR: {fmu: VgaActuator}
  vga_RL: {fmu: VgaActuator}
  vga_RR: {fmu: VgaActuator}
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
inputs:
  car.z_r_FL: 0.0
  car.z_r_FR: 0.0
  car.z_r_RL: 0.0
  car.z_r_RR: 0.0
  car.a_x: 0.0
  car.a_y: 0.0
  ctl.a_x: 0.0
  ctl.a_y: 0.0
  ctl.z_r_FL: 0.0              # the road under the wheel (model mode: tyre deflection)
  ctl.z_r_FR: 0.0              # the road under the wheel (model mode: tyre deflection)
  ctl.z_r_RL: 0.0              # the road under the wheel (model mode: tyre deflection)
  ctl.z_r_RR: 0.0              # the road under the wheel (model mode: tyre deflection)
