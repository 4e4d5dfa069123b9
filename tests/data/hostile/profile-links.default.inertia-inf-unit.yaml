profile: hostile-profile
description: a valid profile; each corpus file breaks one thing
links:
  default: {length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm], inertia: inf kg m^2}
  count: 9
  head: {name: head, length: 14 cm, mass: 0.2 kg, size: [14 cm, 3.3 cm, 5.5 cm]}
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-90deg, 90deg]
  pulse: [500 us, 2500 us]
  max_speed: 300 deg/s
  max_accel: 3000 deg/s^2
  stall_torque: 1.5 N m
  stall_deflection: 3deg
  torque_margin: 0.8
controller:
  protocol: mini-ssc
  baud: 9600
  rate: 30 Hz
  channels: [0, 1, 2, 3, 4, 5, 6, 7]
  device: 12
  options: {ssc_pulse: [500 us, 2500 us]}
calibration:
  offset: [0deg, 0deg, 0deg, 0deg, 0deg, 0deg, 0deg, 0deg]
  sign: [1, 1, 1, 1, 1, 1, 1, 1]
home: [0, 0, 0, 0, 0, 0, 0, 0]
