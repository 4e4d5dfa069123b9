gait: hostile-sequence
blend: inf s
sequence:
  - kind: traveling-wave
    amplitude: 30deg
    waves: 1
    motion: {speed: 5 cm/s, duration: 2 s, ramp: 0.5 s}
  - use: flapping
    motion: {duration: 2 s, ramp: 0.5 s}
