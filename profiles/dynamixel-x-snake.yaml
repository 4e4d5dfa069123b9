profile: dynamixel-x-snake
description: 8 Dynamixel XL430-W250 bus servos, pitch/yaw alternating, Protocol 2.0 at 1 Mbps
notes: |
  ROBOTIS XL430-W250-T datasheet: stall torque 1.4 N m at 11.1 V (1.5 N m at 12 V), no-load
  speed 57 rpm at 12 V (342 deg/s), 57.2 g, 28.5 x 46.5 x 34 mm; position mode 0-4095 over one
  turn, 2048 = centre (0.088 deg per tick). Each module is a servo plus a frame bracket: 6 cm
  joint to joint and 80 g (our estimate). The head carries a U2D2 interface and a battery
  (10 cm, 150 g, estimated). The +-100 deg range is where adjacent brackets meet (estimated:
  measure yours). The bus runs at 1 Mbps (set with Dynamixel Wizard; factory default is 57600).
links:
  default: {length: 6 cm, mass: 80 g, size: [6 cm, 4.65 cm, 3.4 cm]}
  count: 9
  head: {name: head, length: 10 cm, mass: 150 g, size: [10 cm, 4.65 cm, 3.4 cm]}
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-100deg, 100deg]
  ticks: {centre: 2048, per_turn: 4096, min: 0, max: 4095}
  max_speed: 342 deg/s
  stall_torque: 1.4 N m
  # Yield at stall with the factory gains (control table, Position P Gain(84) = 640, I = 0): the
  # position loop drives PWM = KPP x error, KPP = 640 / 128 = 5 PWM counts per tick of error, and
  # full drive (PWM Limit 885 = 100 %, which gives the stall torque) at 885 / 5 = 177 ticks =
  # 177 x 360/4096 = 15.6 deg. A stiffer servo needs a higher P gain: 16383 (the maximum) gives 0.6 deg.
  stall_deflection: 15.6deg
  torque_margin: 0.8
controller:
  protocol: dynamixel2
  baud: 1000000
  rate: 50 Hz
  channels: [1, 2, 3, 4, 5, 6, 7, 8]
  end: hold
  torque_after: "on"
home: [0, 0, 0, 0, 0, 0, 0, 0]
