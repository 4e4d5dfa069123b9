gait: hostile-speed
kind: traveling-wave
amplitude: 30deg
waves: 1
motion: {speed: !!int "abc", duration: 2 s, accel: 0.1 m/s^2}
