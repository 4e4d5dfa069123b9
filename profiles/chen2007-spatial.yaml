profile: chen2007-spatial
description: Chen et al. 2007 robot, 9 modules + head, rotated 90 deg in turn (Fig. 2b); Mini SSC II
notes: |
  Modules: 7 cm x 3.3 cm x 5.5 cm, 0.1 kg each (chapter section 2). Nine modules and one head; the
  head (controller) is fixed to module 1, so the chain has 9 rigid bodies and 8 joints ("four
  combined joints", section 4.2) and a body length of 0.70 m (section 4.2), which makes the head
  link 14 cm; its mass (0.2 kg: module + head board) is our estimate, the chapter gives none.
  Joints alternate pitch and yaw from the head (Fig. 2b, Fig. 11).
  Servo: the chapter names no servo. Its experiments measured up to 0.82 N m of joint torque (20 deg
  carpet slope, section 3.3), so its servos deliver at least that; with our 0.8 torque margin that
  needs about 1.0 N m of stall torque, and we take 1.5 N m (a common 15 kg cm standard-size hobby
  servo). Range +-90 deg, 500-2500 us and 300 deg/s are that class's usual datasheet values.
  Controller: "Serial Servo Controllers ... up to eight servos" (section 2) matches the Scott
  Edwards Mini SSC II: 3 bytes per servo at 9600 baud, so at most 40 frames/s for 8 servos.
  Calibration offsets are zero here: measure your own robot's and put them in a copy of this file.
links:
  default: {length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm]}
  count: 9
  head: {name: head, length: 14 cm, mass: 0.2 kg, size: [14 cm, 3.3 cm, 5.5 cm]}
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-90deg, 90deg]
  pulse: [500 us, 2500 us]
  max_speed: 300 deg/s
  stall_torque: 1.5 N m
  stall_deflection: 3deg        # yield off target at stall torque: a digital hobby servo reaches full drive
                                # a few degrees off its target (typical; the datasheets give no figure)
  torque_margin: 0.8
controller:
  protocol: mini-ssc
  baud: 9600
  rate: 30 Hz
  channels: [0, 1, 2, 3, 4, 5, 6, 7]
  end: hold
calibration:
  offset: [0deg, 0deg, 0deg, 0deg, 0deg, 0deg, 0deg, 0deg]
  sign: [1, 1, 1, 1, 1, 1, 1, 1]
home: [0, 0, 0, 0, 0, 0, 0, 0]
