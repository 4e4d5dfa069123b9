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
motion: {frequency: 0.3 Hz, duration: 200000 s, ramp: 0.5 s}
environment: {friction: 0.3, slope: 0deg}
