gait: hostile-speed
kind: traveling-wave
amplitude: 1e308 deg
waves: 1
motion: {speed: 5 cm/s, duration: 2 s, accel: 0.1 m/s^2}
