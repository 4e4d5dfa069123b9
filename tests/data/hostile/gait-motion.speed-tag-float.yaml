gait: hostile-speed
kind: traveling-wave
amplitude: 30deg
waves: 1
motion: {speed: !!float "x", duration: 2 s, accel: 0.1 m/s^2}
