profile: hostile-bus
links:
  default: {length: 6 cm, mass: 80 g}
  count: 9
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-100deg, 100deg]
  ticks: {centre: -1e400, per_turn: 4096, min: 0, max: 4095}
  max_speed: 342 deg/s
  stall_torque: 1.4 N m
controller:
  protocol: dynamixel2
  baud: 1000000
  rate: 50 Hz
  channels: [1, 2, 3, 4, 5, 6, 7, 8]
