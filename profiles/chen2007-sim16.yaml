profile: chen2007-sim16
description: The chapter's simulation body (section 3.2), 16 links of 0.1 m, 15 pitch joints, L = 1.6 m
notes: |
  Section 3.2: L = 1.6 m, n = 16, l = 0.1 m, m = 0.1 kg, I = 0.0001 kg m^2 (about the bending
  axis), g = 9.8. The chapter gives no cross-section for this body: we use its module's
  3.3 cm x 5.5 cm. It is a simulation body with no servos; the servo values below are a common
  35 kg cm class hobby servo (3.4 N m stall, 400 deg/s no load, +-90 deg on 500-2500 us), chosen
  so the body is buildable: in MuJoCo (gaitc simulate sim16-wave) its joints need up to 2.5 N m,
  where a 25 kg cm servo would run at stall. 15 servos need a controller with 15+ channels: a Pololu Mini
  Maestro 18 on its compact protocol at 115200 baud.
links:
  default: {length: 10 cm, mass: 0.1 kg, size: [10 cm, 3.3 cm, 5.5 cm], inertia: 1e-4 kg m^2}
  count: 16
joints:
  axes: [pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch, pitch]
servo:
  range: [-90deg, 90deg]
  pulse: [500 us, 2500 us]
  max_speed: 400 deg/s
  stall_torque: 35 kg cm
  stall_deflection: 3deg        # yield off target at stall torque: a digital hobby servo reaches full drive
                                # a few degrees off its target (typical; the datasheets give no figure)
  torque_margin: 0.8
controller:
  protocol: maestro
  model: mini18
  baud: 115200
  rate: 100 Hz
  channels: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14]
