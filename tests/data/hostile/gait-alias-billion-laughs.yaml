gait: hostile
description: a valid gait; each corpus file breaks one thing
kind: lateral-rolling
amplitude: {pitch: 20deg, yaw: 20deg}
waves: 1
phase: 90deg
n: {pitch: 4, yaw: 4}
offset: 0deg
direction: forward
rate: 30 Hz
motion: {frequency: 0.3 Hz, duration: 2 s, ramp: 0.5 s}
environment: {friction: 0.3, slope: 0deg}
a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]
a1: &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
a2: &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
a3: &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
a4: &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
a5: &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
a6: &a6 [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]
a7: &a7 [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]
a8: &a8 [*a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7]
