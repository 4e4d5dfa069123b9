gait: hostile-speed
kind: traveling-wave
amplitude: "pi/1e-400"
waves: 1
motion: {speed: 5 cm/s, duration: 2 s, accel: 0.1 m/s^2}
