profile: hostile-profile
description: a valid profile; each corpus file breaks one thing
links:
  default: {length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm], inertia: 1e-4 kg m^2}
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
m0: &m0 {a: 1, b: 2, c: 3, d: 4, e: 5, f: 6, g: 7, h: 8, i: 9}
m1: &m1 {k0: *m0, k1: *m0, k2: *m0, k3: *m0, k4: *m0, k5: *m0, k6: *m0, k7: *m0, k8: *m0}
m2: &m2 {k0: *m1, k1: *m1, k2: *m1, k3: *m1, k4: *m1, k5: *m1, k6: *m1, k7: *m1, k8: *m1}
m3: &m3 {k0: *m2, k1: *m2, k2: *m2, k3: *m2, k4: *m2, k5: *m2, k6: *m2, k7: *m2, k8: *m2}
m4: &m4 {k0: *m3, k1: *m3, k2: *m3, k3: *m3, k4: *m3, k5: *m3, k6: *m3, k7: *m3, k8: *m3}
m5: &m5 {k0: *m4, k1: *m4, k2: *m4, k3: *m4, k4: *m4, k5: *m4, k6: *m4, k7: *m4, k8: *m4}
m6: &m6 {k0: *m5, k1: *m5, k2: *m5, k3: *m5, k4: *m5, k5: *m5, k6: *m5, k7: *m5, k8: *m5}
m7: &m7 {k0: *m6, k1: *m6, k2: *m6, k3: *m6, k4: *m6, k5: *m6, k6: *m6, k7: *m6, k8: *m6}
m8: &m8 {k0: *m7, k1: *m7, k2: *m7, k3: *m7, k4: *m7, k5: *m7, k6: *m7, k7: *m7, k8: *m7}
