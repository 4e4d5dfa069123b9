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
b0: &b0 {x0: 0, x1: 1, x2: 2, x3: 3, x4: 4, x5: 5, x6: 6, x7: 7, x8: 8, x9: 9, x10: 10, x11: 11, x12: 12, x13: 13, x14: 14, x15: 15, x16: 16, x17: 17, x18: 18, x19: 19, x20: 20, x21: 21, x22: 22, x23: 23, x24: 24, x25: 25, x26: 26, x27: 27, x28: 28, x29: 29, x30: 30, x31: 31, x32: 32, x33: 33, x34: 34, x35: 35, x36: 36, x37: 37, x38: 38, x39: 39, x40: 40, x41: 41, x42: 42, x43: 43, x44: 44, x45: 45, x46: 46, x47: 47, x48: 48, x49: 49}
b1: &b1 {<<: [*b0, *b0, *b0, *b0, *b0, *b0, *b0, *b0, *b0, *b0], y1: 1}
b2: &b2 {<<: [*b1, *b1, *b1, *b1, *b1, *b1, *b1, *b1, *b1, *b1], y2: 1}
b3: &b3 {<<: [*b2, *b2, *b2, *b2, *b2, *b2, *b2, *b2, *b2, *b2], y3: 1}
b4: &b4 {<<: [*b3, *b3, *b3, *b3, *b3, *b3, *b3, *b3, *b3, *b3], y4: 1}
b5: &b5 {<<: [*b4, *b4, *b4, *b4, *b4, *b4, *b4, *b4, *b4, *b4], y5: 1}
b6: &b6 {<<: [*b5, *b5, *b5, *b5, *b5, *b5, *b5, *b5, *b5, *b5], y6: 1}
b7: &b7 {<<: [*b6, *b6, *b6, *b6, *b6, *b6, *b6, *b6, *b6, *b6], y7: 1}
