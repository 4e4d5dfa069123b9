gait: hostile-speed
kind: traveling-wave
amplitude: 30deg
waves: 1
motion: {speed: 5 cm/s, duration: 2 s, accel: !!float "x"}
